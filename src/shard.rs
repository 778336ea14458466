//! One process's share of a list of work, for running a batch on many machines with the engine
//! they already have (a Kubernetes Indexed Job, a Slurm job array, GNU parallel over ssh): item k
//! of the list goes to shard k mod N, so the shards together do every item once, and each item's
//! output is what one unsharded run writes for it.

/// Shard `index` of `count` (0 ≤ index < count).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// Why a shard could not be worked out.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ShardError {
    #[error(
        "\"{0}\" is not a shard: write I/N (0 ≤ I < N), env/N (I from JOB_COMPLETION_INDEX or SLURM_ARRAY_TASK_ID) or env (Slurm's index and count)"
    )]
    Syntax(String),
    #[error("shard {index} of {count} does not exist: the index must be below the count")]
    OutOfRange { index: usize, count: usize },
    #[error("{0} is not set (or not a number): the shard's index or count comes from it")]
    Environment(&'static str),
    /// A stepped Slurm array (`--array=0-8:2`) whose task id is not on a step.
    #[error(
        "SLURM_ARRAY_TASK_ID {id} is not SLURM_ARRAY_TASK_MIN {min} plus a multiple of SLURM_ARRAY_TASK_STEP {step}"
    )]
    OffStep { id: usize, min: usize, step: usize },
}

impl Shard {
    /// The whole list: one shard.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Reads `I/N`, `env/N` or `env`, taking what `env` names from `var` (the process's
    /// environment, or a map in tests): the index from `JOB_COMPLETION_INDEX` (Kubernetes) or
    /// `SLURM_ARRAY_TASK_ID` (minus `SLURM_ARRAY_TASK_MIN`, for arrays that do not start at 0,
    /// divided by `SLURM_ARRAY_TASK_STEP`, for stepped arrays such as `--array=0-8:2`, whose ids
    /// 0, 2, … 8 are shards 0, 1, … 4); the count, for a bare `env`, from
    /// `SLURM_ARRAY_TASK_COUNT`.
    pub fn parse(spec: &str, var: impl Fn(&str) -> Option<String>) -> Result<Shard, ShardError> {
        let number = |name: &'static str| -> Result<usize, ShardError> {
            var(name)
                .and_then(|v| v.trim().parse().ok())
                .ok_or(ShardError::Environment(name))
        };
        let env_index = || -> Result<usize, ShardError> {
            if var("JOB_COMPLETION_INDEX").is_some() {
                return number("JOB_COMPLETION_INDEX");
            }
            let id = number("SLURM_ARRAY_TASK_ID")?;
            let min = match var("SLURM_ARRAY_TASK_MIN") {
                Some(_) => number("SLURM_ARRAY_TASK_MIN")?,
                None => 0,
            };
            let step = match var("SLURM_ARRAY_TASK_STEP") {
                Some(_) => number("SLURM_ARRAY_TASK_STEP")?,
                None => 1,
            };
            if step == 0 {
                return Err(ShardError::Environment("SLURM_ARRAY_TASK_STEP"));
            }
            let offset = id
                .checked_sub(min)
                .ok_or(ShardError::Environment("SLURM_ARRAY_TASK_MIN"))?;
            if offset % step != 0 {
                return Err(ShardError::OffStep { id, min, step });
            }
            Ok(offset / step)
        };
        let syntax = || ShardError::Syntax(spec.to_string());
        let (index, count) = match spec.trim().split_once('/') {
            None if spec.trim() == "env" => (env_index()?, number("SLURM_ARRAY_TASK_COUNT")?),
            None => return Err(syntax()),
            Some((i, n)) => {
                let count: usize = n.trim().parse().map_err(|_| syntax())?;
                let index = match i.trim() {
                    "env" => env_index()?,
                    i => i.parse().map_err(|_| syntax())?,
                };
                (index, count)
            }
        };
        if count == 0 || index >= count {
            return Err(ShardError::OutOfRange { index, count });
        }
        Ok(Shard { index, count })
    }

    /// Whether item `k` of the list is this shard's.
    pub fn takes(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// The name of a file that every shard writes one of (a summary, not an item's output):
    /// `STEM.EXT` for the whole list, `STEM-I-of-N.EXT` for a shard, so that shards writing to one
    /// folder do not overwrite each other's.
    pub fn file_name(&self, stem: &str, ext: &str) -> String {
        if self.count == 1 {
            format!("{stem}.{ext}")
        } else {
            format!("{stem}-{}-of-{}.{ext}", self.index, self.count)
        }
    }

    /// This shard's items of `items`, with their places in the whole list.
    pub fn select<T>(&self, items: impl IntoIterator<Item = T>) -> Vec<(usize, T)> {
        items
            .into_iter()
            .enumerate()
            .filter(|(k, _)| self.takes(*k))
            .collect()
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "shard {} of {}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_are_named_after_their_shard() {
        assert_eq!(Shard::ALL.file_name("grades", "csv"), "grades.csv");
        let shard = Shard { index: 2, count: 5 };
        assert_eq!(shard.file_name("grades", "json"), "grades-2-of-5.json");
    }

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let pairs: Vec<(String, String)> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |name| {
            pairs
                .iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| v.clone())
        }
    }

    #[test]
    fn the_shards_together_take_every_item_once() {
        for count in 1..=5 {
            let mut taken = vec![0; 23];
            for index in 0..count {
                let shard = Shard { index, count };
                for (k, _) in shard.select(0..23) {
                    taken[k] += 1;
                }
            }
            assert!(taken.iter().all(|&t| t == 1), "{count}: {taken:?}");
        }
        assert_eq!(Shard::ALL.select(["a", "b"]), vec![(0, "a"), (1, "b")]);
    }

    #[test]
    fn explicit_kubernetes_and_slurm_shards() {
        let none = env(&[]);
        assert_eq!(Shard::parse("1/3", &none), Ok(Shard { index: 1, count: 3 }));
        assert_eq!(
            Shard::parse("3/3", &none),
            Err(ShardError::OutOfRange { index: 3, count: 3 })
        );
        assert!(matches!(
            Shard::parse("0/0", &none),
            Err(ShardError::OutOfRange { .. })
        ));
        assert!(matches!(
            Shard::parse("x/3", &none),
            Err(ShardError::Syntax(_))
        ));
        assert!(matches!(
            Shard::parse("2", &none),
            Err(ShardError::Syntax(_))
        ));
        assert_eq!(
            Shard::parse("env/4", &none),
            Err(ShardError::Environment("SLURM_ARRAY_TASK_ID"))
        );
        let k8s = env(&[("JOB_COMPLETION_INDEX", "2")]);
        assert_eq!(
            Shard::parse("env/4", &k8s),
            Ok(Shard { index: 2, count: 4 })
        );
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "7"),
            ("SLURM_ARRAY_TASK_MIN", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ]);
        assert_eq!(
            Shard::parse("env", &slurm),
            Ok(Shard { index: 2, count: 3 })
        );
        assert_eq!(
            Shard::parse("env/10", &slurm),
            Ok(Shard {
                index: 2,
                count: 10
            })
        );
        let broken = env(&[("JOB_COMPLETION_INDEX", "two")]);
        assert_eq!(
            Shard::parse("env/4", &broken),
            Err(ShardError::Environment("JOB_COMPLETION_INDEX"))
        );
    }

    #[test]
    fn a_stepped_slurm_array_gives_every_shard_once() {
        // sbatch --array=0-4:2: tasks 0, 2 and 4, three of them.
        let shards: Vec<_> = [0, 2, 4]
            .iter()
            .map(|id| {
                let id = id.to_string();
                let pairs = [
                    ("SLURM_ARRAY_TASK_ID", id.as_str()),
                    ("SLURM_ARRAY_TASK_MIN", "0"),
                    ("SLURM_ARRAY_TASK_MAX", "4"),
                    ("SLURM_ARRAY_TASK_STEP", "2"),
                    ("SLURM_ARRAY_TASK_COUNT", "3"),
                ];
                let slurm = env(&pairs);
                Shard::parse("env", &slurm)
            })
            .collect();
        assert_eq!(
            shards,
            (0..3)
                .map(|index| Ok(Shard { index, count: 3 }))
                .collect::<Vec<_>>()
        );
        // --array=3-9:3 (3, 6, 9) with env/3.
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "9"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
            ("SLURM_ARRAY_TASK_STEP", "3"),
        ]);
        assert_eq!(
            Shard::parse("env/3", &slurm),
            Ok(Shard { index: 2, count: 3 })
        );
        let off = env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ]);
        assert_eq!(
            Shard::parse("env", &off),
            Err(ShardError::OffStep {
                id: 3,
                min: 0,
                step: 2
            })
        );
        let zero = env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_STEP", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ]);
        assert_eq!(
            Shard::parse("env", &zero),
            Err(ShardError::Environment("SLURM_ARRAY_TASK_STEP"))
        );
    }
}
