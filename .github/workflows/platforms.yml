# FMUs for every desktop platform, built where each platform's toolchain
# lives and merged into one artifact. The Linux runner builds linux64 (the
# glibc 2.17 floor, through cargo-zigbuild) and the Windows and macOS runners
# build their own platforms natively; the merge job checks that every
# description is identical (same sources, same GUIDs) and writes each FMU
# and SSP once with all three binaries. `cargo xtask fmu --merge` is the
# same step a developer runs by hand; the test suite exercises it on
# folders laid out like these artifacts (tests/tests/platforms.rs).
name: platforms

on:
  push:
  workflow_dispatch:

jobs:
  build:
    strategy:
      fail-fast: false
      matrix:
        include:
          - os: ubuntu-22.04
            platform: linux64
          - os: windows-2022
            platform: win64
          # FMI 2.0's darwin64 is x86_64 macOS: an Intel runner.
          - os: macos-13
            platform: darwin64
    runs-on: ${{ matrix.os }}
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Package the default FMUs and systems for ${{ matrix.platform }}
        run: cargo xtask fmu --platforms ${{ matrix.platform }} --out fmus-${{ matrix.platform }}
      - uses: actions/upload-artifact@v4
        with:
          name: fmus-${{ matrix.platform }}
          path: fmus-${{ matrix.platform }}/*

  merge:
    needs: build
    runs-on: ubuntu-22.04
    steps:
      - uses: actions/checkout@v4
      - uses: actions/download-artifact@v4
        with:
          pattern: fmus-*
      - name: Merge into multi-platform FMUs and SSPs
        run: cargo xtask fmu --merge fmus-linux64 fmus-win64 fmus-darwin64 --out fmus
      - name: Validate with fmpy
        run: |
          python3 -m pip install fmpy==0.3.32
          for f in fmus/*.fmu; do fmpy validate "$f"; done
      - uses: actions/upload-artifact@v4
        with:
          name: fmus
          path: fmus/*
