//! The Grübler mobility (4.10) of hrp2c's closed-chain postures against the instantaneous
//! mobility `nv − rank J_c` at random configurations, and redundant contacts, where the count
//! is generic and the rank is not.
mod common;
use common::*;
use osid_stability::{ContactJoint, StabilityError, posture_mobility};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn weld(f: &str) -> ContactJoint {
    ContactJoint::Weld(f.into())
}
fn point(f: &str) -> ContactJoint {
    ContactJoint::Point(f.into())
}

#[test]
fn grubler_equals_the_rank_count_away_from_singularities() {
    let model = hrp2c();
    let postures: Vec<(&str, Vec<ContactJoint>, i64)> = vec![
        ("free", vec![], 36),
        ("standing", vec![weld("r_sole"), weld("l_sole")], 24),
        ("armchair: feet and a seat point", vec![weld("r_sole"), weld("l_sole"), point("BODY")], 21),
        ("ladder: feet and grasps", vec![weld("r_sole"), weld("l_sole"), weld("r_gripper"), weld("l_gripper")], 12),
        ("one foot, one hand point", vec![weld("r_sole"), point("l_gripper")], 27),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (name, contacts, expected) in postures {
        for _ in 0..5 {
            let q = osid_rbd::random_configuration(&model, &mut rng);
            let m = posture_mobility(&model, &q, &contacts).unwrap();
            assert_eq!(m.grubler, expected, "{name}");
            assert_eq!(m.instantaneous as i64, m.grubler, "{name}: rank {} at a random q", m.constraint_rank);
        }
    }
}

#[test]
fn redundant_contacts_defeat_the_count_but_not_the_rank() {
    // A sole welded and one of its own corners as a point: the corner adds no constraint, so the
    // Grübler count (27) undercounts the real mobility (30), an over-constrained mechanism.
    let model = hrp2c();
    let q = hrp2c_crouched(&model, 0.6);
    let m = posture_mobility(&model, &q, &[weld("r_sole"), point("r_sole_fl")]).unwrap();
    assert_eq!(m.grubler, 27);
    assert_eq!(m.constraint_rank, 6);
    assert_eq!(m.instantaneous, 30);
}

#[test]
fn an_unknown_frame_is_an_error() {
    let model = hrp2c();
    let q = hrp2c_straight(&model);
    assert_eq!(posture_mobility(&model, &q, &[weld("r_foot_typo")]), Err(StabilityError::UnknownFrame("r_foot_typo".into())));
    let mut bad = q.clone();
    bad[7] = f64::NAN;
    assert!(matches!(posture_mobility(&model, &bad, &[]), Err(StabilityError::NonFinite(_))));
}
