//! What `bench sim --collider a,b` reports per terrain collider: MuJoCo's warnings, the
//! profile's collision and solver shares, and the exact/mujoco speed ratio (`docs/bench.md`).

use serde_json::{Value, json};

use crate::mj::{self, Data, TerrainCollider, Warning};

/// MuJoCo's warning kinds as the report names them.
const KINDS: [(Warning, &str); 6] = [
    (Warning::ContactFull, "contact_full"),
    (Warning::ConstraintFull, "constraint_full"),
    (Warning::BadQacc, "bad_qacc"),
    (Warning::BadQpos, "bad_qpos"),
    (Warning::BadQvel, "bad_qvel"),
    (Warning::BadCtrl, "bad_ctrl"),
];

/// Per kind, the warnings MuJoCo counted in `datas` since each one's last reset; `contact_full`
/// and `constraint_full` are the arena running out.
pub fn warnings_by_kind<'a>(datas: impl Iterator<Item = &'a Data>) -> Value {
    let mut counts = [0u64; KINDS.len()];
    for d in datas {
        for (n, (kind, _)) in counts.iter_mut().zip(KINDS) {
            *n += u64::from(d.warning_count(kind));
        }
    }
    let map: serde_json::Map<String, Value> = KINDS
        .iter()
        .zip(counts)
        .map(|((_, name), n)| (name.to_string(), json!(n)))
        .collect();
    Value::Object(map)
}

/// Warning messages MuJoCo raised process-wide while `f` ran (it raises one per kind and data
/// block between resets, then only counts), with `f`'s result.
pub fn counting_warnings<T>(f: impl FnOnce() -> T) -> (T, u64) {
    let before = mj::global_warning_count();
    let out = f();
    (out, mj::global_warning_count() - before)
}

/// The collision and solver fractions of a [`super::RawStepper::profile`] (null without one).
pub fn stage_shares(profile: &Value) -> Value {
    let fractions = &profile["stage_fractions"];
    if fractions.is_null() {
        return Value::Null;
    }
    json!({
        "collision": fractions["collision"],
        "solver": fractions["solver"],
    })
}

/// exact's rate over mujoco's, when both were measured.
pub fn exact_over_mujoco(rates: &[(TerrainCollider, f64)]) -> Option<f64> {
    let rate = |c| rates.iter().find(|(k, _)| *k == c).map(|(_, r)| *r);
    Some(rate(TerrainCollider::Exact)? / rate(TerrainCollider::Mujoco)?)
}

/// `--collider` as given, each once, in order; refused when empty.
pub fn distinct(colliders: &[TerrainCollider]) -> anyhow::Result<Vec<TerrainCollider>> {
    let mut out: Vec<TerrainCollider> = Vec::new();
    for &c in colliders {
        if !out.contains(&c) {
            out.push(c);
        }
    }
    anyhow::ensure!(!out.is_empty(), "--collider names no collider");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratio_needs_both_and_duplicates_collapse() {
        use TerrainCollider::{Exact, Mujoco};
        assert_eq!(
            exact_over_mujoco(&[(Mujoco, 200.0), (Exact, 300.0)]),
            Some(1.5)
        );
        assert_eq!(exact_over_mujoco(&[(Mujoco, 200.0)]), None);
        assert_eq!(distinct(&[Exact, Mujoco, Exact]).unwrap(), [Exact, Mujoco]);
        assert!(distinct(&[]).is_err());
        let p = json!({"stage_fractions": {"collision": 0.25, "solver": 0.5, "step": 1.0}});
        assert_eq!(stage_shares(&p), json!({"collision": 0.25, "solver": 0.5}));
        assert!(stage_shares(&Value::Null).is_null());
    }
}
