use super::RewardInput;
use crate::env::RewardScales;

/// A named reward term and where its scale lives in the config.
pub struct RewardTerm {
    pub name: &'static str,
    pub scale: fn(&RewardScales) -> f64,
    pub value: fn(&RewardInput) -> f64,
}

/// Every term, in the order metrics report them.
pub const REWARD_TERMS: &[RewardTerm] = &[
    RewardTerm {
        name: "tracking_lin_vel",
        scale: |s| s.tracking_lin_vel,
        value: tracking_lin_vel,
    },
    RewardTerm {
        name: "tracking_ang_vel",
        scale: |s| s.tracking_ang_vel,
        value: tracking_ang_vel,
    },
    RewardTerm {
        name: "lin_vel_z",
        scale: |s| s.lin_vel_z,
        value: lin_vel_z,
    },
    RewardTerm {
        name: "ang_vel_xy",
        scale: |s| s.ang_vel_xy,
        value: ang_vel_xy,
    },
    RewardTerm {
        name: "base_height",
        scale: |s| s.base_height,
        value: base_height,
    },
    RewardTerm {
        name: "torques",
        scale: |s| s.torques,
        value: torques,
    },
    RewardTerm {
        name: "dof_acc",
        scale: |s| s.dof_acc,
        value: dof_acc,
    },
    RewardTerm {
        name: "action_rate",
        scale: |s| s.action_rate,
        value: action_rate,
    },
    RewardTerm {
        name: "collision",
        scale: |s| s.collision,
        value: collision,
    },
    RewardTerm {
        name: "torque_limits",
        scale: |s| s.torque_limits,
        value: torque_limits,
    },
    RewardTerm {
        name: "dof_vel_limits",
        scale: |s| s.dof_vel_limits,
        value: dof_vel_limits,
    },
    RewardTerm {
        name: "feet_contact_forces",
        scale: |s| s.feet_contact_forces,
        value: feet_contact_forces,
    },
    RewardTerm {
        name: "feet_stumble",
        scale: |s| s.feet_stumble,
        value: feet_stumble,
    },
    RewardTerm {
        name: "swing_force_tracking",
        scale: |s| s.swing_force_tracking,
        value: swing_force_tracking,
    },
    RewardTerm {
        name: "stance_force_tracking",
        scale: |s| s.stance_force_tracking,
        value: stance_force_tracking,
    },
    RewardTerm {
        name: "stance_velocity_tracking",
        scale: |s| s.stance_velocity_tracking,
        value: stance_velocity_tracking,
    },
    RewardTerm {
        name: "raibert_footswing",
        scale: |s| s.raibert_footswing,
        value: raibert_footswing,
    },
    RewardTerm {
        name: "swing_height",
        scale: |s| s.swing_height,
        value: swing_height,
    },
];

/// Terms added after runs had been shipped: metrics.csv gets their column only when they are on,
/// so the header of a run that does not use them stays the one it was trained with and its
/// `--resume` keeps its rows.
pub const LOGGED_ONLY_WHEN_ON: &[&str] = &["feet_stumble"];

fn sq(x: f64) -> f64 {
    x * x
}

fn norm_sq(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum()
}

/// exp(-|v_cmd,xy - v_xy|^2 / sigma), base-frame velocity against the yaw-frame command
/// (legged_gym's approximation for a nearly level base).
pub fn tracking_lin_vel(r: &RewardInput) -> f64 {
    let e = sq(r.command[0] - r.state.lin_vel[0]) + sq(r.command[1] - r.state.lin_vel[1]);
    (-e / r.tracking_sigma).exp()
}

/// exp(-(w_cmd - w_z)^2 / sigma).
pub fn tracking_ang_vel(r: &RewardInput) -> f64 {
    (-sq(r.command[2] - r.state.ang_vel[2]) / r.tracking_sigma).exp()
}

/// v_z^2.
pub fn lin_vel_z(r: &RewardInput) -> f64 {
    sq(r.state.lin_vel[2])
}

/// w_x^2 + w_y^2.
pub fn ang_vel_xy(r: &RewardInput) -> f64 {
    sq(r.state.ang_vel[0]) + sq(r.state.ang_vel[1])
}

/// (base height above the ground - target)^2.
pub fn base_height(r: &RewardInput) -> f64 {
    sq(r.state.base_pos[2] - r.ground_under_base - r.base_height_target)
}

/// |tau|^2.
pub fn torques(r: &RewardInput) -> f64 {
    norm_sq(&r.state.torques)
}

/// |qddot|^2.
pub fn dof_acc(r: &RewardInput) -> f64 {
    norm_sq(&r.state.qddot)
}

/// |a_t - a_{t-1}|^2.
pub fn action_rate(r: &RewardInput) -> f64 {
    r.actions
        .iter()
        .zip(r.last_actions)
        .map(|(a, b)| sq(a - b))
        .sum()
}

/// Number of penalized bodies in contact.
pub fn collision(r: &RewardInput) -> f64 {
    r.state.penalized_contact.iter().filter(|c| **c).count() as f64
}

/// sum max(|tau| - soft * limit, 0).
pub fn torque_limits(r: &RewardInput) -> f64 {
    r.state
        .torques
        .iter()
        .zip(r.torque_limits)
        .map(|(t, l)| (t.abs() - r.soft_torque_limit * l).max(0.0))
        .sum()
}

/// sum max(|qdot| - limit, 0).
pub fn dof_vel_limits(r: &RewardInput) -> f64 {
    r.state
        .qdot
        .iter()
        .map(|v| (v.abs() - r.joint_velocity_limit).max(0.0))
        .sum()
}

/// sum over feet max(|f| - f_limit, 0).
pub fn feet_contact_forces(r: &RewardInput) -> f64 {
    r.state
        .foot_force
        .iter()
        .map(|f| (norm_sq(f).sqrt() - r.max_contact_force).max(0.0))
        .sum()
}

/// Number of feet pushing into a steep face: in contact (|F| > 1 N, as for contact
/// detection) with a horizontal force above `stumble_ratio` times the vertical one. Flat ground
/// cannot trigger it below the friction coefficient; a foot against a riser does
/// (docs/rewards.md, "feet_stumble").
pub fn feet_stumble(r: &RewardInput) -> f64 {
    r.state
        .foot_force
        .iter()
        .filter(|f| pushes_into_a_face(f, r.stumble_ratio, 1.0))
        .count() as f64
}

/// Whether a foot's ground force `f` (world frame, N) is above `min_force` and its horizontal
/// part above `ratio` times its vertical one: the foot pushes into a face steeper than the
/// friction cone allows on flat ground, such as a stair riser.
pub fn pushes_into_a_face(f: &[f64; 3], ratio: f64, min_force: f64) -> bool {
    let horizontal = (sq(f[0]) + sq(f[1])).sqrt();
    norm_sq(&f[..]) > sq(min_force) && horizontal > ratio * f[2].abs()
}

/// sum (1 - C_i) exp(-|F_i|^2 / sigma_cf): feet meant to swing carry no force.
pub fn swing_force_tracking(r: &RewardInput) -> f64 {
    r.state
        .foot_force
        .iter()
        .zip(r.desired_contact)
        .map(|(f, c)| (1.0 - c) * (-norm_sq(f) / r.sigma_force).exp())
        .sum()
}

/// sum C_i (1 - exp(-|F_i|^2 / sigma_cf)): feet meant to stand carry load. The mirror of
/// swing_force_tracking (ours, not Walk These Ways'): without it a foot in the air during its
/// stance phase costs nothing, and a light robot learns to hop through most of each stance.
pub fn stance_force_tracking(r: &RewardInput) -> f64 {
    r.state
        .foot_force
        .iter()
        .zip(r.desired_contact)
        .map(|(f, c)| c * (1.0 - (-norm_sq(f) / r.sigma_force).exp()))
        .sum()
}

/// sum C_i exp(-|v_xy,i|^2 / sigma_cv): feet meant to stand do not slide.
pub fn stance_velocity_tracking(r: &RewardInput) -> f64 {
    r.state
        .foot_vel
        .iter()
        .zip(r.desired_contact)
        .map(|(v, c)| c * (-(sq(v[0]) + sq(v[1])) / r.sigma_velocity).exp())
        .sum()
}

/// sum |p_des - p|^2 over feet, xy in the base's yaw frame relative to the base.
pub fn raibert_footswing(r: &RewardInput) -> f64 {
    let (s, c) = r.state.yaw.sin_cos();
    r.state
        .foot_pos
        .iter()
        .zip(r.raibert_targets)
        .map(|(p, target)| {
            let dx = p[0] - r.state.base_pos[0];
            let dy = p[1] - r.state.base_pos[1];
            let local = [c * dx + s * dy, -s * dx + c * dy];
            sq(target[0] - local[0]) + sq(target[1] - local[1])
        })
        .sum()
}

/// sum (h_target - h_foot)^2 (1 - C_i), foot height above the ground under it; the target is
/// the swing bump times the commanded height plus the foot radius.
pub fn swing_height(r: &RewardInput) -> f64 {
    (0..r.state.foot_pos.len())
        .map(|i| {
            let target = r.swing_height * r.swing_bump[i] + r.foot_radii[i];
            let h = r.state.foot_pos[i][2] - r.ground_under_feet[i];
            sq(target - h) * (1.0 - r.desired_contact[i])
        })
        .sum()
}

#[cfg(test)]
mod tests {
    //! Each term on a hand-built state; expected values computed by hand from the formulas.
    use super::*;
    use crate::env::RobotState;

    struct Case {
        state: RobotState,
        actions: Vec<f64>,
        last_actions: Vec<f64>,
        limits: Vec<f64>,
        ground_feet: Vec<f64>,
        radii: Vec<f64>,
        contact: Vec<f64>,
        bump: Vec<f64>,
        raibert: Vec<[f64; 2]>,
    }

    /// Two joints, two feet, a base at (1, 2, 0.3) heading +x.
    fn case() -> Case {
        let state = RobotState {
            base_pos: [1.0, 2.0, 0.3],
            base_quat: [1.0, 0.0, 0.0, 0.0],
            lin_vel: [0.4, -0.1, 0.2],
            ang_vel: [0.3, -0.4, 0.5],
            projected_gravity: [0.0, 0.0, -1.0],
            yaw: 0.0,
            roll: 0.0,
            pitch: 0.0,
            q: vec![0.1, -0.2],
            qdot: vec![25.0, -3.0],
            qddot: vec![100.0, -200.0],
            torques: vec![10.0, -30.0],
            foot_pos: vec![[1.2, 2.1, 0.05], [0.8, 1.9, 0.02]],
            foot_vel: vec![[0.3, 0.4, 0.0], [0.0, 0.0, 0.0]],
            foot_force: vec![[0.0, 0.0, 0.0], [3.0, 0.0, 4.0]],
            penalized_contact: vec![true, false, true],
            termination_contact: false,
        };
        Case {
            state,
            actions: vec![0.5, -0.5],
            last_actions: vec![0.2, 0.5],
            limits: vec![12.0, 25.0],
            ground_feet: vec![0.0, 0.0],
            radii: vec![0.02, 0.02],
            contact: vec![0.0, 1.0],
            bump: vec![1.0, 0.0],
            raibert: vec![[0.25, 0.1], [-0.2, -0.1]],
        }
    }

    fn input(c: &Case) -> RewardInput<'_> {
        RewardInput {
            state: &c.state,
            command: [0.5, 0.0, 0.1],
            actions: &c.actions,
            last_actions: &c.last_actions,
            torque_limits: &c.limits,
            base_height_target: 0.25,
            ground_under_base: 0.0,
            ground_under_feet: &c.ground_feet,
            foot_radii: &c.radii,
            desired_contact: &c.contact,
            swing_bump: &c.bump,
            raibert_targets: &c.raibert,
            tracking_sigma: 0.15,
            sigma_force: 100.0,
            sigma_velocity: 10.0,
            swing_height: 0.08,
            joint_velocity_limit: 20.0,
            soft_torque_limit: 1.0,
            max_contact_force: 4.0,
            stumble_ratio: 5.0,
        }
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }

    #[test]
    fn a_push_into_a_face_is_a_mostly_horizontal_force() {
        // On flat ground with friction 1 the force stays inside the cone: |F_xy| <= |F_z|.
        assert!(!pushes_into_a_face(&[30.0, 0.0, 30.0], 2.0, 1.0));
        // Against a riser the face's normal is nearly horizontal: 70 degrees from vertical.
        let (s, c) = 70f64.to_radians().sin_cos();
        assert!(pushes_into_a_face(&[-40.0 * s, 0.0, 40.0 * c], 2.0, 1.0));
        // The same direction below the force floor is no contact at all.
        assert!(!pushes_into_a_face(&[-0.9 * s, 0.0, 0.9 * c], 2.0, 1.0));
    }

    #[test]
    fn task_terms() {
        let c = case();
        let r = input(&c);
        // e = (0.5 - 0.4)^2 + (0 + 0.1)^2 = 0.02
        close(tracking_lin_vel(&r), (-0.02f64 / 0.15).exp());
        // e = (0.1 - 0.5)^2 = 0.16
        close(tracking_ang_vel(&r), (-0.16f64 / 0.15).exp());
    }

    #[test]
    fn stability_terms() {
        let c = case();
        let r = input(&c);
        close(lin_vel_z(&r), 0.04);
        close(ang_vel_xy(&r), 0.09 + 0.16);
        close(base_height(&r), 0.05 * 0.05);
    }

    #[test]
    fn smoothness_terms() {
        let c = case();
        let r = input(&c);
        close(torques(&r), 100.0 + 900.0);
        close(dof_acc(&r), 1e4 + 4e4);
        close(action_rate(&r), 0.09 + 1.0);
    }

    #[test]
    fn safety_terms() {
        let c = case();
        let r = input(&c);
        close(collision(&r), 2.0);
        // |10| - 12 < 0; |-30| - 25 = 5
        close(torque_limits(&r), 5.0);
        // 25 - 20 = 5; 3 < 20
        close(dof_vel_limits(&r), 5.0);
        // foot 2: |(3, 0, 4)| = 5, 5 - 4 = 1
        close(feet_contact_forces(&r), 1.0);
        // Foot 2: horizontal 3 N < 5 x 4 N vertical; foot 1 carries no force.
        close(feet_stumble(&r) + 1.0, 1.0);
    }

    #[test]
    fn a_foot_pushing_into_a_riser_stumbles() {
        let mut c = case();
        // Foot 1 against a wall: 12 N horizontal, 2 N vertical (ratio 6 > 5); foot 2 just
        // below the ratio (10 N vs 2 N, ratio 5, not above it); a third foot's 0.6 N push is
        // under the 1 N contact threshold even though it is all horizontal.
        c.state.foot_force = vec![[12.0, 0.0, -2.0], [6.0, 8.0, 2.0], [0.6, 0.0, 0.0]];
        close(feet_stumble(&input(&c)), 1.0);
        let mut r = input(&c);
        r.stumble_ratio = 4.0;
        close(feet_stumble(&r), 2.0);
    }

    #[test]
    fn gait_terms() {
        let c = case();
        let r = input(&c);
        // Foot 1 swings (C = 0) with no force: exp(0) = 1; foot 2 stands: weight 0.
        close(swing_force_tracking(&r), 1.0);
        // Foot 2 stands (C = 1) with |F|^2 = 25 N^2, sigma 100: 1 - exp(-0.25); foot 1 swings.
        close(stance_force_tracking(&r), 1.0 - (-0.25f64).exp());
        // Foot 2 stands (C = 1) still: exp(0) = 1; foot 1 swings: weight 0.
        close(stance_velocity_tracking(&r), 1.0);
        // Foot 1 at (0.2, 0.1) from the base vs (0.25, 0.1); foot 2 at (-0.2, -0.1) exact.
        close(raibert_footswing(&r), 0.05 * 0.05);
        // Foot 1 swings: target 0.08 + 0.02 = 0.1 vs 0.05 above ground -> 0.0025; foot 2 stands.
        close(swing_height(&r), 0.05 * 0.05);
    }

    #[test]
    fn raibert_is_measured_in_the_yaw_frame() {
        let mut c = case();
        // Turn the base by 90 deg: the world offset (0.2, 0.1) of foot 1 is (0.1, -0.2) in
        // the yaw frame.
        c.state.yaw = std::f64::consts::FRAC_PI_2;
        c.raibert = vec![[0.1, -0.2], [-0.1, 0.2]];
        close(raibert_footswing(&input(&c)) + 1.0, 1.0);
    }

    #[test]
    fn every_term_has_a_unique_name() {
        let mut names: Vec<_> = REWARD_TERMS.iter().map(|t| t.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), REWARD_TERMS.len());
    }
}
