//! SI units a model may declare, with their base-unit exponents for `UnitDefinitions`.

/// Exponents of (kg, m, s, A, K, mol, cd, rad) and the unit symbol.
pub struct UnitDef {
    pub name: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub rad: i32,
}

const fn u(name: &'static str, kg: i32, m: i32, s: i32, a: i32, rad: i32) -> UnitDef {
    UnitDef {
        name,
        kg,
        m,
        s,
        a,
        rad,
    }
}

/// Every unit symbol the models use. A unit missing here makes XML generation fail loudly
/// (a test renders every model), so no FMU ships with an undefined unit.
pub const KNOWN_UNITS: &[UnitDef] = &[
    u("m", 0, 1, 0, 0, 0),
    u("m/s", 0, 1, -1, 0, 0),
    u("m/s2", 0, 1, -2, 0, 0),
    u("m3", 0, 3, 0, 0, 0),
    u("1/m", 0, -1, 0, 0, 0),
    u("s", 0, 0, 1, 0, 0),
    u("Hz", 0, 0, -1, 0, 0),
    u("kg", 1, 0, 0, 0, 0),
    u("kg.m2", 1, 2, 0, 0, 0),
    u("N", 1, 1, -2, 0, 0),
    u("N/m", 1, 0, -2, 0, 0),
    u("N.s/m", 1, 0, -1, 0, 0),
    u("N.m", 1, 2, -2, 0, 0),
    u("N.m/rad", 1, 2, -2, 0, -1),
    u("N.m.s/rad", 1, 2, -1, 0, -1),
    u("N/A", 1, 1, -2, -1, 0),
    u("N/A2", 1, 1, -2, -2, 0),
    u("N/(m.A)", 1, 0, -2, -1, 0),
    u("N.s/(m.A)", 1, 0, -1, -1, 0),
    u("N2", 2, 2, -4, 0, 0),
    u("N4", 4, 4, -8, 0, 0),
    u("N4.s", 4, 4, -7, 0, 0),
    u("rad", 0, 0, 0, 0, 1),
    u("rad/s", 0, 0, -1, 0, 1),
    u("rad/s2", 0, 0, -2, 0, 1),
    u("A", 0, 0, 0, 1, 0),
    u("A/s", 0, 0, -1, 1, 0),
    u("W", 1, 2, -3, 0, 0),
    u("J", 1, 2, -2, 0, 0),
    u("1/s", 0, 0, -1, 0, 0),
    u("1/m2", 0, -2, 0, 0, 0),
];

pub fn lookup(name: &str) -> Option<&'static UnitDef> {
    KNOWN_UNITS.iter().find(|u| u.name == name)
}
