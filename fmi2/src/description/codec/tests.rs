//! What only the codec's insides can show: a length is bounded by the
//! input before anything is allocated, and a body whose checksum holds is
//! still refused when it is not what `put` writes.

use super::*;

fn reader(bytes: &[u8]) -> Reader<'_> {
    Reader { bytes, pos: 0 }
}

#[test]
fn a_length_beyond_the_input_is_refused_before_allocating() {
    // Four thousand million items of eight bytes claimed in eight bytes.
    let claim = [0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0];
    assert_eq!(Vec::<u64>::get(&mut reader(&claim)), None);
    assert_eq!(String::get(&mut reader(&claim)), None);
    // Exactly as many as fit is fine.
    let two = [2, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0];
    assert_eq!(Vec::<u32>::get(&mut reader(&two)), Some(vec![1, 2]));
}

#[test]
fn tags_and_flags_outside_their_range_are_refused() {
    assert_eq!(bool::get(&mut reader(&[2])), None);
    assert_eq!(Option::<u32>::get(&mut reader(&[2, 0, 0, 0, 0])), None);
    assert_eq!(Causality::get(&mut reader(&[6])), None);
    assert_eq!(
        Causality::get(&mut reader(&[5])),
        Some(Causality::Independent)
    );
    assert_eq!(TypeKind::get(&mut reader(&[5])), None);
    assert_eq!(
        String::get(&mut reader(&[2, 0, 0, 0, 0xff, 0xfe])),
        None,
        "not UTF-8"
    );
}

/// `body` under a header whose checksum and length hold.
fn sealed(body: &[u8]) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&format().to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&checksum(body).to_le_bytes());
    out.extend_from_slice(body);
    out
}

#[test]
fn a_sealed_body_is_still_read_strictly() {
    let d = ModelDescription::default();
    let good = encode(&d);
    let body = &good[32..];
    assert_eq!(sealed(body), good);
    assert_eq!(decode(&sealed(body)), Some(d));
    let mut extra = body.to_vec();
    extra.push(0);
    assert_eq!(decode(&sealed(&extra)), None, "bytes after the description");
    assert_eq!(decode(&sealed(&body[..body.len() - 1])), None, "one short");
    // The same description under another format's number.
    let mut other = sealed(body);
    other[8] ^= 1;
    assert_eq!(decode(&other), None);
}

#[test]
fn the_shape_names_every_type_the_codec_writes() {
    let shape = SHAPE.split_whitespace().collect::<Vec<_>>().join(" ");
    for t in [
        "ModelDescription",
        "ScalarVariable",
        "VariableKind",
        "TypeKind",
        "Clock",
        "Element",
    ] {
        assert!(shape.contains(&format!(" {t} {{")), "{t}");
    }
    // A field's type is part of it: retyping one changes the format.
    assert!(
        shape.contains("value_reference : u32") || shape.contains("value_reference: u32"),
        "{shape}"
    );
}
