#!/usr/bin/env python3
"""Regenerates manifest.csv of the default labelled set (see README.md for what it is).

The labels come from a rule-of-thumb expert model written here in closed form. It uses no fuzzy
system, so tuning the shipped rules against it is a real fitting problem (the fuzzy rules cannot
reproduce it exactly). Deterministic: a fixed seed, Python's Mersenne Twister.
"""
import random

SEED = 2001  # the year of Howard et al.

# 17 scenes, like the paper's 17 training images: (kind, slope range, small, large, separation).
SCENES = [
    ("flat smooth", (0.00, 0.10), (0.00, 0.15), (0.00, 0.05), (0.70, 1.00)),
    ("flat smooth", (0.00, 0.10), (0.05, 0.25), (0.00, 0.10), (0.60, 0.90)),
    ("flat gravel", (0.00, 0.15), (0.50, 0.90), (0.00, 0.10), (0.40, 0.80)),
    ("flat gravel", (0.05, 0.20), (0.60, 1.00), (0.05, 0.15), (0.30, 0.60)),
    ("flat boulders far apart", (0.00, 0.15), (0.10, 0.40), (0.40, 0.70), (0.60, 0.90)),
    ("flat boulder field", (0.00, 0.15), (0.20, 0.60), (0.60, 1.00), (0.00, 0.30)),
    ("gentle slope smooth", (0.25, 0.40), (0.00, 0.20), (0.00, 0.10), (0.60, 1.00)),
    ("gentle slope smooth", (0.30, 0.45), (0.10, 0.30), (0.00, 0.10), (0.50, 0.90)),
    ("gentle slope gravel", (0.30, 0.50), (0.50, 0.90), (0.00, 0.15), (0.30, 0.70)),
    ("gentle slope boulders", (0.30, 0.50), (0.20, 0.50), (0.50, 0.90), (0.10, 0.40)),
    ("slope scattered rocks", (0.40, 0.60), (0.30, 0.60), (0.20, 0.40), (0.40, 0.70)),
    ("steep smooth", (0.70, 0.90), (0.00, 0.20), (0.00, 0.10), (0.60, 1.00)),
    ("steep gravel", (0.75, 0.95), (0.50, 0.90), (0.00, 0.15), (0.30, 0.60)),
    ("steep boulders", (0.70, 0.95), (0.20, 0.50), (0.60, 1.00), (0.00, 0.30)),
    ("flat mixed", (0.05, 0.20), (0.30, 0.60), (0.20, 0.45), (0.30, 0.60)),
    ("moderate slope smooth", (0.50, 0.65), (0.00, 0.20), (0.00, 0.10), (0.60, 0.90)),
    ("moderate slope boulders", (0.50, 0.65), (0.30, 0.60), (0.50, 0.80), (0.10, 0.40)),
]


def clamp(x, lo, hi):
    return max(lo, min(hi, x))


def expert(slope, small, large, separation):
    """Traversability 0..10 from what a processed image shows (the rule of thumb)."""
    # Slope costs nothing up to 0.2 of the rover's rated incline and everything at 0.9.
    slope_hazard = clamp((slope - 0.2) / 0.7, 0.0, 1.0)
    # Large rocks are the main hazard, made worse when they stand close together; gravel (small
    # rocks) slows the rover but rarely stops it.
    rock_hazard = clamp(0.3 * small + large * (1.2 - 0.7 * separation), 0.0, 1.0)
    worst, other = max(slope_hazard, rock_hazard), min(slope_hazard, rock_hazard)
    return 10.0 * (1.0 - worst) * (1.0 - 0.4 * other)


def main():
    rng = random.Random(SEED)
    rows = []
    for i, (kind, *ranges) in enumerate(SCENES, start=1):
        slope, small, large, separation = (round(rng.uniform(lo, hi), 3) for lo, hi in ranges)
        base = expert(slope, small, large, separation)
        # Processed image: the expert sees about what the system sees; rating noise sd 0.5.
        processed = clamp(base + rng.gauss(0.0, 0.5), 0.0, 10.0)
        # Raw image: the expert also sees what extraction drops (soft soil, shadows, rocks below
        # the detection size): a hidden hazard in [0, 1] costs up to 2 points; noise sd 0.8.
        hidden = rng.random()
        raw = clamp(base - 2.0 * hidden * rng.random() + rng.gauss(0.0, 0.8), 0.0, 10.0)
        rows.append((f"t{i:02d}", small, large, separation, slope, round(raw * 2) / 2,
                     round(processed * 2) / 2, kind))
    with open("manifest.csv", "w") as out:
        out.write("id,small_rocks,large_rocks,separation,slope,label_raw,label_processed\n")
        for r in rows:
            out.write(f"{r[0]},{r[1]:g},{r[2]:g},{r[3]:g},{r[4]:g},{r[5]:g},{r[6]:g}\n")
    for r in rows:
        print(f"{r[0]}  {r[7]:<24} raw {r[5]:4g}  processed {r[6]:4g}")


if __name__ == "__main__":
    main()
