//! The methods a run compares: a list of [`MethodFactory`]s, each offering named
//! configurations. Adding a method family is one line: `.with(MyFactory)`.
//!
//! The built-in methods are registered in one place, `skelbench_builtins::registry()`.

use std::sync::Arc;

use skelbench_method::MethodFactory;

/// One (factory, configuration) pair of a run.
#[derive(Clone)]
pub struct Entry {
    /// The factory.
    pub factory: Arc<dyn MethodFactory>,
    /// The configuration name.
    pub config: String,
}

impl Entry {
    /// `family/config`, the name the report uses.
    pub fn label(&self) -> String {
        format!("{}/{}", self.factory.name(), self.config)
    }

    /// The family's name.
    pub fn family(&self) -> String {
        self.factory.name().to_owned()
    }
}

impl std::fmt::Debug for Entry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.label())
    }
}

/// The registered method factories, in registration order.
#[derive(Clone, Default)]
pub struct Registry {
    factories: Vec<Arc<dyn MethodFactory>>,
}

/// A `--method` or `--reading` selection that matches nothing.
#[derive(Debug, thiserror::Error)]
pub enum SelectError {
    /// No such family.
    #[error("--method {spec}: no method family {family:?} (registered: {registered})")]
    UnknownFamily { spec: String, family: String, registered: String },
    /// No such configuration.
    #[error("--method {spec}: {family} has no configuration {config:?} (offered: {offered})")]
    UnknownConfig { spec: String, family: String, config: String, offered: String },
    /// A reading that no selected family offers.
    #[error("--reading {reading}: no selected method offers it")]
    UnknownReading { reading: String },
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Registry {
        Registry::default()
    }

    /// Registers one more factory.
    ///
    /// # Panics
    /// If a family of the same name is registered already (a second one could never be
    /// selected: `--method NAME` and the report's labels name families by name).
    pub fn with(self, factory: impl MethodFactory + 'static) -> Registry {
        self.with_arc(Arc::new(factory))
    }

    /// Registers one more shared factory (panics as [`Registry::with`]).
    pub fn with_arc(mut self, factory: Arc<dyn MethodFactory>) -> Registry {
        assert!(
            self.factory(factory.name()).is_none(),
            "a method family named {:?} is registered already (registered: {})",
            factory.name(),
            self.families().join(", ")
        );
        self.factories.push(factory);
        self
    }

    /// The registered families' names.
    pub fn families(&self) -> Vec<String> {
        self.factories.iter().map(|f| f.name().to_owned()).collect()
    }

    /// The factory called `name`.
    pub fn factory(&self, name: &str) -> Option<Arc<dyn MethodFactory>> {
        self.factories.iter().find(|f| f.name() == name).cloned()
    }

    /// The (factory, configuration) pairs selected by `methods` (each `FAMILY` for all its
    /// configurations or `FAMILY/CONFIG`; empty: every family's suite configurations,
    /// [`MethodFactory::suite_configurations`]) and `readings` (configuration
    /// names kept; empty: all), in registration and offer order, without repeats.
    pub fn entries(&self, methods: &[String], readings: &[String]) -> Result<Vec<Entry>, SelectError> {
        let mut out: Vec<Entry> = Vec::new();
        let mut push = |e: Entry| {
            if !out.iter().any(|o| o.label() == e.label()) {
                out.push(e);
            }
        };
        if methods.is_empty() {
            for f in &self.factories {
                for c in f.suite_configurations() {
                    push(Entry { factory: f.clone(), config: c });
                }
            }
        } else {
            for spec in methods {
                let (family, config) = match spec.split_once('/') {
                    Some((f, c)) => (f, Some(c)),
                    None => (spec.as_str(), None),
                };
                let factory = self.factory(family).ok_or_else(|| SelectError::UnknownFamily {
                    spec: spec.clone(),
                    family: family.to_owned(),
                    registered: self.families().join(", "),
                })?;
                let offered = factory.configurations();
                match config {
                    Some(c) if offered.iter().any(|o| o == c) => push(Entry { factory: factory.clone(), config: c.to_owned() }),
                    Some(c) => {
                        return Err(SelectError::UnknownConfig {
                            spec: spec.clone(),
                            family: family.to_owned(),
                            config: c.to_owned(),
                            offered: offered.join(", "),
                        })
                    }
                    None => offered.into_iter().for_each(|c| push(Entry { factory: factory.clone(), config: c })),
                }
            }
        }
        if !readings.is_empty() {
            for r in readings {
                if !out.iter().any(|e| &e.config == r) {
                    return Err(SelectError::UnknownReading { reading: r.clone() });
                }
            }
            out.retain(|e| readings.contains(&e.config));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use skelbench_method::{Method, MethodError};
    use skelbench_scene::{RenderMesh, Scene};

    /// A family offering `a`, `b`, `slow`, with `slow` left out of the suite run.
    struct Family;

    impl MethodFactory for Family {
        fn name(&self) -> &str {
            "fam"
        }
        fn configurations(&self) -> Vec<String> {
            ["a", "b", "slow"].map(String::from).to_vec()
        }
        fn suite_configurations(&self) -> Vec<String> {
            ["a", "b"].map(String::from).to_vec()
        }
        fn build(&self, _: &Scene, _: &RenderMesh, config: &str) -> Result<Box<dyn Method>, MethodError> {
            Err(MethodError::Failed { method: config.into(), cause: "not built in this test".into() })
        }
    }

    fn labels(entries: &[Entry]) -> Vec<String> {
        entries.iter().map(|e| e.label()).collect()
    }

    #[test]
    #[should_panic(expected = "a method family named \"fam\" is registered already (registered: fam)")]
    fn a_second_family_of_the_same_name_is_refused() {
        let _ = Registry::new().with(Family).with(Family);
    }

    #[test]
    fn the_suite_runs_suite_configurations_and_naming_a_family_runs_all() {
        let r = Registry::new().with(Family);
        assert_eq!(labels(&r.entries(&[], &[]).unwrap()), ["fam/a", "fam/b"]);
        assert_eq!(labels(&r.entries(&["fam".into()], &[]).unwrap()), ["fam/a", "fam/b", "fam/slow"]);
        assert_eq!(labels(&r.entries(&["fam/slow".into()], &[]).unwrap()), ["fam/slow"]);
        assert!(matches!(r.entries(&["fam/c".into()], &[]), Err(SelectError::UnknownConfig { .. })));
    }
}
