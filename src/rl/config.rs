//! PPO and actor-critic configuration. Defaults are rsl_rl / legged_gym's
//! (`LeggedRobotCfgPPO`), see docs/learning.md, "PPO" and "Networks".

use serde::{Deserialize, Serialize};

use crate::config::{InvalidValue, Validate, check};
use crate::nn::{Activation, AdamConfig};

/// The widest hidden layer a config may ask for.
pub const MAX_WIDTH: usize = 16_384;
/// The most gradient shards per minibatch a config may ask for.
pub const MAX_GRAD_SHARDS: usize = 4096;
/// The largest tile (samples or sequences run through a network at once) a config may ask for.
pub const MAX_TILE: usize = 65_536;

/// Learning-rate schedule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LrSchedule {
    /// Constant learning rate.
    Fixed,
    /// rsl_rl's adaptive rule, applied per minibatch: KL > 2 x desired: lr /= factor (floor
    /// `lr_min`); 0 < KL < desired / 2: lr *= factor (cap `lr_max`).
    Adaptive,
}

/// PPO hyperparameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Clip range epsilon of the probability ratio (and of the value change when the value loss
    /// is clipped); positive.
    pub clip_param: f32,
    /// Discount factor gamma, in [0, 1].
    pub gamma: f32,
    /// GAE lambda, in [0, 1].
    pub lam: f32,
    /// Initial (and, with the fixed schedule, constant) Adam learning rate; positive.
    pub learning_rate: f32,
    /// Learning-rate schedule.
    pub schedule: LrSchedule,
    /// Target KL divergence of the adaptive schedule; positive when the schedule is adaptive.
    pub desired_kl: f32,
    /// Lower bound of the adaptive learning rate; positive, at most `lr_max`.
    pub lr_min: f32,
    /// Upper bound of the adaptive learning rate.
    pub lr_max: f32,
    /// Multiplicative step of the adaptive learning rate; above 1.
    pub lr_factor: f32,
    /// Passes over the rollout per update; at least 1.
    pub num_learning_epochs: usize,
    /// Minibatches per pass: 1 to the rollout size (`env.num_envs` x `num_steps_per_env`).
    /// Each minibatch has rollout / this samples (rounded down); the remainder of the shuffled
    /// rollout sits out that pass.
    pub num_mini_batches: usize,
    /// Environment steps per env per rollout; at least 1.
    pub num_steps_per_env: usize,
    /// Weight of the value loss; not negative.
    pub value_loss_coef: f32,
    /// Clip the value loss (max of the clipped and unclipped squared errors).
    pub use_clipped_value_loss: bool,
    /// Weight of the entropy bonus; not negative.
    pub entropy_coef: f32,
    /// Floor of the policy's action std (in action units): after each optimizer step every
    /// log_std below ln(min_action_std) is raised to it, so exploration cannot collapse on a
    /// curriculum that still asks for new motions. 0 (the default) leaves the std free; not
    /// negative.
    pub min_action_std: f32,
    /// Global gradient-norm clip; positive.
    pub max_grad_norm: f32,
    /// Normalize advantages over the whole rollout (mean 0, std 1).
    pub normalize_advantage: bool,
    /// Adam moments and epsilon.
    pub adam: AdamConfig,
    /// Fixed number of gradient shards per minibatch (the unit of parallel work; results are
    /// identical for any thread count because shard gradients are summed in order); 1 to 4096.
    pub grad_shards: usize,
    /// Samples per tile: each shard runs forward and backward on tiles of this many samples,
    /// sized so a tile's activations stay in L2 cache; 1 to 65536.
    pub tile: usize,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            clip_param: 0.2,
            gamma: 0.99,
            lam: 0.95,
            learning_rate: 1e-3,
            schedule: LrSchedule::Adaptive,
            desired_kl: 0.01,
            lr_min: 1e-5,
            lr_max: 1e-2,
            lr_factor: 1.5,
            num_learning_epochs: 5,
            num_mini_batches: 4,
            num_steps_per_env: 24,
            value_loss_coef: 1.0,
            use_clipped_value_loss: true,
            entropy_coef: 0.01,
            min_action_std: 0.0,
            max_grad_norm: 1.0,
            normalize_advantage: true,
            adam: AdamConfig::default(),
            grad_shards: 16,
            tile: 256,
        }
    }
}

impl PpoConfig {
    /// Checks `num_mini_batches` against the rollout of `num_envs` envs: every minibatch must
    /// hold at least one sample.
    pub fn validate_rollout(&self, num_envs: usize) -> Result<(), InvalidValue> {
        let rollout = num_envs.saturating_mul(self.num_steps_per_env);
        check::count("num_mini_batches", self.num_mini_batches, 1..=rollout).map_err(|e| {
            e.hint(format_args!(
                "the rollout has env.num_envs x ppo.num_steps_per_env = {num_envs} x {} = \
                 {rollout} samples",
                self.num_steps_per_env
            ))
        })
    }
}

impl Validate for PpoConfig {
    /// Checks every key on its own; [`PpoConfig::validate_rollout`] checks the minibatches
    /// against the env count.
    fn validate(&self) -> Result<(), InvalidValue> {
        check::positive("clip_param", self.clip_param)?;
        check::in_range("gamma", self.gamma, 0.0..=1.0)?;
        check::in_range("lam", self.lam, 0.0..=1.0)?;
        check::positive("learning_rate", self.learning_rate)?;
        if self.schedule == LrSchedule::Adaptive {
            let adaptive = |e: InvalidValue| e.hint("schedule = \"adaptive\"");
            check::positive("desired_kl", self.desired_kl).map_err(adaptive)?;
            check::positive("lr_min", self.lr_min).map_err(adaptive)?;
            check::positive("lr_max", self.lr_max).map_err(adaptive)?;
            check::ordered_pair("lr_max", [self.lr_min, self.lr_max])
                .map_err(|e| e.hint("[lr_min, lr_max]"))?;
            check::finite("lr_factor", self.lr_factor)?;
            if self.lr_factor <= 1.0 {
                return Err(InvalidValue::new(
                    "lr_factor",
                    format!("{} must be above 1", self.lr_factor),
                ));
            }
        }
        check::at_least_one("num_learning_epochs", self.num_learning_epochs)?;
        check::at_least_one("num_mini_batches", self.num_mini_batches)?;
        check::at_least_one("num_steps_per_env", self.num_steps_per_env)?;
        check::non_negative("value_loss_coef", self.value_loss_coef)?;
        check::non_negative("entropy_coef", self.entropy_coef)?;
        check::non_negative("min_action_std", self.min_action_std)?;
        check::positive("max_grad_norm", self.max_grad_norm)?;
        self.adam.validate_within("adam")?;
        check::count("grad_shards", self.grad_shards, 1..=MAX_GRAD_SHARDS)?;
        check::count("tile", self.tile, 1..=MAX_TILE)
    }
}

impl Validate for AdamConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        check::in_range("beta1", self.beta1, 0.0..=1.0)?;
        check::below("beta1", self.beta1, 1.0)?;
        check::in_range("beta2", self.beta2, 0.0..=1.0)?;
        check::below("beta2", self.beta2, 1.0)?;
        check::positive("eps", self.eps)
    }
}

/// A contiguous block of observation features.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObsSlice {
    /// First feature.
    pub offset: usize,
    /// Number of features; at least 1.
    pub len: usize,
}

impl ObsSlice {
    /// One past the last feature.
    pub fn end(&self) -> usize {
        self.offset + self.len
    }
}

impl Validate for ObsSlice {
    fn validate(&self) -> Result<(), InvalidValue> {
        check::at_least_one("len", self.len)?;
        check::count("offset", self.offset, 0..=usize::MAX - self.len)
    }
}

/// One encoder of the stage-2 actor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EncoderConfig {
    /// The observation features it reads.
    pub input: ObsSlice,
    /// Hidden widths (at least one layer; widths 1 to 16384).
    pub hidden: Vec<usize>,
    /// Latent size; 1 to 16384.
    pub latent: usize,
}

impl Validate for EncoderConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        self.input.validate_within("input")?;
        check::widths("hidden", &self.hidden, MAX_WIDTH)?;
        check::count("latent", self.latent, 1..=MAX_WIDTH)
    }
}

/// The paper's stage-2 actor: terrain encoder g_e, privileged encoder g_p, and a low-level
/// net on [l_e, l_p, proprioception + command].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EncodersConfig {
    /// g_e: height scan i_e -> l_e.
    pub terrain: EncoderConfig,
    /// g_p: privileged state s_p -> l_p.
    pub privileged: EncoderConfig,
    /// Features passed straight to the low-level net (proprioception o_p and command).
    pub proprio: ObsSlice,
}

impl Default for EncodersConfig {
    /// The hexapod layout: o_p (60) + command (3) at 0..63, s_p (42) at 63..105, i_e (187) at
    /// 105..292; g_e [256, 128] -> 16, g_p [64, 32] -> 8.
    fn default() -> Self {
        Self {
            terrain: EncoderConfig {
                input: ObsSlice {
                    offset: 105,
                    len: 187,
                },
                hidden: vec![256, 128],
                latent: 16,
            },
            privileged: EncoderConfig {
                input: ObsSlice {
                    offset: 63,
                    len: 42,
                },
                hidden: vec![64, 32],
                latent: 8,
            },
            proprio: ObsSlice { offset: 0, len: 63 },
        }
    }
}

impl Validate for EncodersConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        self.terrain.validate_within("terrain")?;
        self.privileged.validate_within("privileged")?;
        self.proprio.validate_within("proprio")
    }
}

/// Actor-critic networks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActorCriticConfig {
    /// Hidden widths of the actor (the low-level net when `encoders` is set); at least one
    /// layer, widths 1 to 16384.
    pub actor_hidden: Vec<usize>,
    /// Hidden widths of the critic; at least one layer, widths 1 to 16384.
    pub critic_hidden: Vec<usize>,
    /// Hidden activation of every MLP.
    pub activation: Activation,
    /// Activation of the actor's output (the paper's stage-2 low-level net uses tanh).
    pub actor_output_activation: Activation,
    /// Initial standard deviation of the Gaussian policy (a state-independent parameter);
    /// positive.
    pub init_noise_std: f32,
    /// Stage-2 encoders; absent for the stage-1 MLP actor.
    pub encoders: Option<EncodersConfig>,
    /// Seed of the parameter initialization.
    pub seed: u64,
}

impl Default for ActorCriticConfig {
    /// Stage 1: actor [128, 128, 64], critic [128, 256, 128], ELU.
    fn default() -> Self {
        Self {
            actor_hidden: vec![128, 128, 64],
            critic_hidden: vec![128, 256, 128],
            activation: Activation::Elu,
            actor_output_activation: Activation::Identity,
            init_noise_std: 1.0,
            encoders: None,
            seed: 0,
        }
    }
}

impl Validate for ActorCriticConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        check::widths("actor_hidden", &self.actor_hidden, MAX_WIDTH)?;
        check::widths("critic_hidden", &self.critic_hidden, MAX_WIDTH)?;
        check::positive("init_noise_std", self.init_noise_std)?;
        match &self.encoders {
            Some(encoders) => encoders.validate_within("encoders"),
            None => Ok(()),
        }
    }
}

impl ActorCriticConfig {
    /// Checks that every encoder input lies inside an actor observation of `obs_size` values
    /// (the size of the layout the config's observation blocks give).
    pub fn validate_inputs(&self, obs_size: usize) -> Result<(), InvalidValue> {
        let Some(e) = &self.encoders else {
            return Ok(());
        };
        for (key, slice) in [
            ("encoders.terrain.input", e.terrain.input),
            ("encoders.privileged.input", e.privileged.input),
            ("encoders.proprio", e.proprio),
        ] {
            if slice.end() > obs_size {
                return Err(InvalidValue::new(
                    key,
                    format!(
                        "values {}..{} lie outside the actor observation of {obs_size} values",
                        slice.offset,
                        slice.end()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The paper's stage-2 teacher: encoders, low-level [256, 128, 64] with tanh output,
    /// critic [512, 256, 128].
    pub fn stage2() -> Self {
        Self {
            actor_hidden: vec![256, 128, 64],
            critic_hidden: vec![512, 256, 128],
            actor_output_activation: Activation::Tanh,
            encoders: Some(EncodersConfig::default()),
            ..Self::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::invalid_after;

    #[test]
    fn defaults_are_rsl_rl_and_unknown_keys_are_refused() {
        let c: PpoConfig = serde_json::from_str("{}").unwrap();
        assert_eq!(c, PpoConfig::default());
        assert_eq!(
            (c.clip_param, c.gamma, c.lam, c.learning_rate),
            (0.2, 0.99, 0.95, 1e-3)
        );
        assert_eq!(
            (
                c.num_learning_epochs,
                c.num_mini_batches,
                c.num_steps_per_env
            ),
            (5, 4, 24)
        );
        assert_eq!(
            (
                c.value_loss_coef,
                c.entropy_coef,
                c.max_grad_norm,
                c.desired_kl
            ),
            (1.0, 0.01, 1.0, 0.01)
        );
        let c: PpoConfig = serde_json::from_str(r#"{"gamma": 0.98, "schedule": "fixed"}"#).unwrap();
        assert_eq!((c.gamma, c.schedule), (0.98, LrSchedule::Fixed));
        let e = serde_json::from_str::<PpoConfig>(r#"{"gama": 0.98}"#).unwrap_err();
        assert!(e.to_string().contains("gama"), "{e}");
        let a: ActorCriticConfig = serde_json::from_str(r#"{"activation": "tanh"}"#).unwrap();
        assert_eq!(a.activation, Activation::Tanh);
        assert_eq!(a.init_noise_std, 1.0);
    }

    type PpoEdit = fn(&mut PpoConfig);

    /// Each edit of the default must be refused with exactly this key and reason.
    fn assert_refused(cases: &[(PpoEdit, &str, &str)]) {
        for (edit, key, reason) in cases {
            let e = invalid_after(edit);
            assert_eq!((e.key.as_str(), e.reason.as_str()), (*key, *reason));
        }
    }

    #[test]
    fn ppo_rates_factors_and_coefficients_are_checked() {
        assert_eq!(PpoConfig::default().validate(), Ok(()));
        let nan = "NaN is not a finite number";
        assert_refused(&[
            (|c| c.learning_rate = f32::NAN, "learning_rate", nan),
            (
                |c| c.learning_rate = f32::INFINITY,
                "learning_rate",
                "inf is not a finite number",
            ),
            (
                |c| c.learning_rate = -1.0,
                "learning_rate",
                "-1 must be positive",
            ),
            (|c| c.gamma = 2.0, "gamma", "2 is outside [0, 1]"),
            (|c| c.lam = -0.1, "lam", "-0.1 is outside [0, 1]"),
            (|c| c.clip_param = 0.0, "clip_param", "0 must be positive"),
            (|c| c.clip_param = f32::NAN, "clip_param", nan),
            (
                |c| c.max_grad_norm = 0.0,
                "max_grad_norm",
                "0 must be positive",
            ),
            (
                |c| c.value_loss_coef = -1.0,
                "value_loss_coef",
                "-1 must not be negative",
            ),
            (
                |c| c.entropy_coef = -0.01,
                "entropy_coef",
                "-0.01 must not be negative",
            ),
            (|c| c.adam.eps = 0.0, "adam.eps", "0 must be positive"),
            (|c| c.adam.beta1 = 1.0, "adam.beta1", "1 must be below 1"),
        ]);
        // gamma and lam of exactly 0 and 1 are legitimate.
        let edge = PpoConfig {
            gamma: 1.0,
            lam: 0.0,
            ..PpoConfig::default()
        };
        assert_eq!(edge.validate(), Ok(()));
    }

    #[test]
    fn adaptive_schedule_keys_are_checked_only_when_adaptive() {
        assert_refused(&[
            (
                |c| c.desired_kl = 0.0,
                "desired_kl",
                "0 must be positive (schedule = \"adaptive\")",
            ),
            (|c| c.lr_factor = 1.0, "lr_factor", "1 must be above 1"),
            (
                |c| c.lr_min = 0.1,
                "lr_max",
                "[0.1, 0.01] must be [min, max] with min <= max ([lr_min, lr_max])",
            ),
        ]);
        let fixed = PpoConfig {
            schedule: LrSchedule::Fixed,
            desired_kl: 0.0,
            lr_factor: 0.0,
            ..PpoConfig::default()
        };
        assert_eq!(fixed.validate(), Ok(()));
    }

    #[test]
    fn ppo_counts_and_the_rollout_split() {
        let zero = "0 must be at least 1";
        assert_refused(&[
            (|c| c.num_mini_batches = 0, "num_mini_batches", zero),
            (|c| c.num_steps_per_env = 0, "num_steps_per_env", zero),
            (|c| c.num_learning_epochs = 0, "num_learning_epochs", zero),
            (|c| c.grad_shards = 0, "grad_shards", zero),
            (
                |c| c.tile = MAX_TILE + 1,
                "tile",
                "65537 is over the limit of 65536",
            ),
        ]);
        // 2 envs x 24 steps = 48 samples: 48 minibatches of one sample is the most.
        let c = PpoConfig {
            num_mini_batches: 48,
            ..PpoConfig::default()
        };
        assert_eq!(c.validate_rollout(2), Ok(()));
        let e = c.validate_rollout(1).unwrap_err();
        assert_eq!(e.key, "num_mini_batches");
        assert!(
            e.reason
                .starts_with("48 is over the limit of 24 (the rollout"),
            "{e}"
        );
        // 48 samples in 5 minibatches of 9: the split need not divide the rollout.
        let c = PpoConfig {
            num_mini_batches: 5,
            ..PpoConfig::default()
        };
        assert_eq!(c.validate_rollout(2), Ok(()));
    }

    #[test]
    fn networks_need_layers_widths_and_a_positive_noise() {
        assert_eq!(ActorCriticConfig::default().validate(), Ok(()));
        assert_eq!(ActorCriticConfig::stage2().validate(), Ok(()));
        type Edit = fn(&mut ActorCriticConfig);
        let cases: [(Edit, &str); 5] = [
            (|c| c.actor_hidden.clear(), "actor_hidden"),
            (|c| c.critic_hidden[1] = 0, "critic_hidden"),
            (|c| c.init_noise_std = -1.0, "init_noise_std"),
            (|c| c.init_noise_std = f32::NAN, "init_noise_std"),
            (|c| c.init_noise_std = 0.0, "init_noise_std"),
        ];
        for (edit, key) in cases {
            assert_eq!(invalid_after(edit).key, key);
        }
        let mut teacher = ActorCriticConfig::stage2();
        teacher.encoders.as_mut().unwrap().terrain.latent = 0;
        assert_eq!(
            teacher.validate().unwrap_err().key,
            "encoders.terrain.latent"
        );
    }
}
