"""The sweep's Monte Carlo draws, written again from the generators'
published definitions (SplitMix64; xoshiro256** by Blackman and Vigna)
and the mapping dfc/src/sweep documents, for tests/sweep.rs: a second
implementation that a wrong one in Rust would disagree with.

    sweep_draws.py STUDY_SEED DESIGN_SEED CASES LOW HIGH

Prints, per case k: the case's seed (SplitMix64 of the study seed and k)
and its one factor's value, low + u (high - low), where u is the first
uniform (53 bits) of the case's own xoshiro256** stream.
"""

import sys

MASK = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15


def splitmix(x):
    z = (x + GOLDEN) & MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def case_seed(study, index):
    return splitmix(study ^ splitmix(index))


def rotl(x, k):
    return ((x << k) | (x >> (64 - k))) & MASK


class Xoshiro:
    def __init__(self, seed):
        s, x = [], seed
        for _ in range(4):
            x = (x + GOLDEN) & MASK
            s.append(splitmix(x))
        self.s = s

    def next(self):
        s = self.s
        r = (rotl((s[1] * 5) & MASK, 7) * 9) & MASK
        t = (s[1] << 17) & MASK
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = rotl(s[3], 45)
        return r

    def uniform(self):
        return (self.next() >> 11) * (1.0 / (1 << 53))


def main(study_seed, design_seed, cases, low, high):
    for k in range(cases):
        u = Xoshiro(case_seed(design_seed ^ 0x5EED0FCA5E5E, k)).uniform()
        print(case_seed(study_seed, k), repr(low + u * (high - low)))


if __name__ == "__main__":
    a = sys.argv[1:]
    main(int(a[0]), int(a[1]), int(a[2]), float(a[3]), float(a[4]))
