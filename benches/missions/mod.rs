//! Missions the benchmarks share: the case study's model and regions.

/// The case study's model and regions, without a spec.
pub const HEADER: &str = "model robot {
    state x, y;
    input ux in [-1, 1];
    input uy in [-1, 1];
    x' = x + ux;
    y' = y + uy;
    init x = 0, y = 5;
}
region SAFE    = box { x in [0, 8], y in [0, 7] };
region TARGET  = box { x in [1, 3], y in [4, 6] };
region HOME    = box { x in [5, 7], y in [4, 6] };
region CHARGER = box { x in [5, 7], y in [1, 3] };
";
