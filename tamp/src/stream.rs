//! Streams: the samplers, tests and cost functions a `stream.pddl` names, bound to Rust code.
//!
//! A stream instance is a stream with its inputs bound; the solver asks it for one batch of
//! outputs per call until it says it is exhausted. Values of the application's type `V`
//! (poses, grasps, configurations, trajectories) live in the solver's store and reach
//! implementations as [`Object`]s. An input of the wrong kind (a configuration where a pose
//! was declared) is a [`StreamError`]: the solver stops with it instead of treating the
//! instance as exhausted.

use migu_pddl::stream::StreamFile;
use std::collections::BTreeMap;
use std::fmt;

/// A PDDL object as a stream sees it: a plain name (a block, a surface) or a value.
#[derive(Debug, Clone, PartialEq)]
pub enum Object<V> {
    /// An object of the problem without a continuous value.
    Symbol(String),
    /// A continuous value produced by a stream or given by the problem.
    Value(V),
}

impl<V> Object<V> {
    /// The value, when the object has one.
    pub fn value(&self) -> Option<&V> {
        match self {
            Object::Value(v) => Some(v),
            Object::Symbol(_) => None,
        }
    }

    /// The name, when the object is a plain symbol.
    pub fn symbol(&self) -> Option<&str> {
        match self {
            Object::Symbol(s) => Some(s),
            Object::Value(_) => None,
        }
    }
}

/// A fluent fact of the state in which a fluent stream's output will be used.
#[derive(Debug, Clone)]
pub struct FluentFact<V> {
    /// The predicate, lower-case.
    pub predicate: String,
    /// Its arguments, each with its name.
    pub args: Vec<(String, Object<V>)>,
}

/// What one call of a generator returns.
#[derive(Debug, Clone)]
pub struct Batch<V> {
    /// New output tuples, each with one value per declared output (may be empty).
    pub outputs: Vec<Vec<V>>,
    /// True when the instance will never produce anything more.
    pub exhausted: bool,
    /// With `exhausted`: the instance stopped at a budget (calls, candidates), not because
    /// nothing more exists, so a plan that needed more from it is not ruled out.
    pub spent: bool,
    /// With `exhausted`: exhausted whatever the fluents ([`done_in_any_state`](Self::done_in_any_state)).
    pub in_any_state: bool,
}

impl<V> Batch<V> {
    /// One output tuple; more may follow.
    pub fn one(values: Vec<V>) -> Self {
        Batch {
            outputs: vec![values],
            exhausted: false,
            spent: false,
            in_any_state: false,
        }
    }

    /// One output tuple and nothing after it.
    pub fn last(values: Vec<V>) -> Self {
        Batch {
            outputs: vec![values],
            exhausted: true,
            spent: false,
            in_any_state: false,
        }
    }

    /// Nothing this time; the instance may be asked again.
    pub fn empty() -> Self {
        Batch {
            outputs: Vec::new(),
            exhausted: false,
            spent: false,
            in_any_state: false,
        }
    }

    /// Nothing now or ever.
    pub fn done() -> Self {
        Batch {
            outputs: Vec::new(),
            exhausted: true,
            spent: false,
            in_any_state: false,
        }
    }

    /// Nothing now or ever, whatever the fluents it was given: a fluent stream whose
    /// answer did not depend on them (a base pose for a grasp with none clear of the fixed
    /// world), so every instance over the same inputs is done too.
    pub fn done_in_any_state() -> Self {
        Batch {
            outputs: Vec::new(),
            exhausted: true,
            spent: false,
            in_any_state: true,
        }
    }

    /// Nothing more: the instance has used its budget (calls, candidates). Unlike
    /// [`done`](Self::done), not a proof that nothing more exists.
    pub fn spent() -> Self {
        Batch {
            outputs: Vec::new(),
            exhausted: true,
            spent: true,
            in_any_state: false,
        }
    }
}

/// A stream instance: a generator over fixed inputs.
pub trait Generator<V> {
    /// Produces the next batch of outputs.
    fn next_batch(&mut self) -> Batch<V>;
}

/// A stream implementation was handed something it cannot use: a bug in the domain, the
/// stream file or the registry, never a sampling failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StreamError {
    /// An input is not of the kind the implementation reads.
    #[error("stream `{stream}`: input {index} (`{found}`) is not {expected}")]
    InputKind {
        /// The stream (or test).
        stream: String,
        /// The input's position, from 0.
        index: usize,
        /// What the input is (its name or the kind of its value).
        found: String,
        /// What was expected, such as `a pose`.
        expected: String,
    },
    /// An input names something the world does not have.
    #[error("stream `{stream}`: {message}")]
    Unknown {
        /// The stream (or test).
        stream: String,
        /// What is unknown.
        message: String,
    },
}

/// Input `k` read by `read` (which returns `None` for a value of another kind); the error
/// says what was expected.
pub fn read_input<V: fmt::Debug, T>(
    stream: &str,
    inputs: &[Object<V>],
    k: usize,
    expected: &str,
    read: impl FnOnce(&V) -> Option<T>,
) -> Result<T, StreamError> {
    let kind_error = |found: String| StreamError::InputKind {
        stream: stream.to_string(),
        index: k,
        found,
        expected: expected.to_string(),
    };
    match inputs.get(k) {
        Some(Object::Value(v)) => {
            let found = format!("{v:?}");
            read(v).ok_or_else(|| kind_error(found.chars().take(60).collect()))
        }
        Some(Object::Symbol(name)) => Err(kind_error(name.clone())),
        None => Err(kind_error("missing".into())),
    }
}

/// Input `k` as a plain symbol (an object, a surface, a goal point's name).
pub fn read_symbol<'a, V>(
    stream: &str,
    inputs: &'a [Object<V>],
    k: usize,
) -> Result<&'a str, StreamError> {
    match inputs.get(k) {
        Some(Object::Symbol(name)) => Ok(name),
        other => Err(StreamError::InputKind {
            stream: stream.to_string(),
            index: k,
            found: if other.is_some() {
                "a value"
            } else {
                "missing"
            }
            .into(),
            expected: "a symbol".into(),
        }),
    }
}

/// What a stream implementation is given when it is instantiated.
pub struct Call<'a, V> {
    /// The stream's name, lower-case (for errors).
    pub stream: &'a str,
    /// The bound inputs, in declaration order.
    pub inputs: &'a [Object<V>],
    /// The fluent facts of the state where the output is used (fluent streams only).
    pub fluents: &'a [FluentFact<V>],
    /// A seed derived from the solver's seed and the instance, so sampling does not depend
    /// on the order in which instances are evaluated.
    pub seed: u64,
}

/// What instantiating a stream gives: its generator, or why its inputs cannot be used.
pub type Instantiated<V> = Result<Box<dyn Generator<V>>, StreamError>;
/// A conditional generator: makes a [`Generator`] for given inputs.
pub type StreamFn<V> = Box<dyn Fn(&Call<'_, V>) -> Instantiated<V> + Send + Sync>;
/// A boolean test of inputs (its name, for errors, and the inputs).
pub type TestFn<V> = Box<dyn Fn(&str, &[Object<V>]) -> Result<bool, StreamError> + Send + Sync>;
/// A numeric function of inputs (a cost).
pub type FunctionFn<V> = Box<dyn Fn(&[Object<V>]) -> f64 + Send + Sync>;

/// A generator made from a closure called once per batch.
pub struct FnGenerator<F>(pub F);

impl<V, F: FnMut() -> Batch<V>> Generator<V> for FnGenerator<F> {
    fn next_batch(&mut self) -> Batch<V> {
        (self.0)()
    }
}

/// An implementation of a declared stream.
pub enum Implementation<V> {
    /// A generator with `outputs` outputs.
    Stream {
        /// Number of inputs.
        inputs: usize,
        /// Number of outputs.
        outputs: usize,
        /// The instantiating function.
        make: StreamFn<V>,
    },
    /// A test (a stream without outputs, or a `:predicate`).
    Test {
        /// Number of inputs.
        inputs: usize,
        /// The test.
        test: TestFn<V>,
    },
    /// A `:function`.
    Function {
        /// Number of arguments.
        inputs: usize,
        /// The function.
        eval: FunctionFn<V>,
    },
}

impl<V> Implementation<V> {
    fn shape(&self) -> (usize, usize, &'static str) {
        match self {
            Implementation::Stream {
                inputs, outputs, ..
            } => (*inputs, *outputs, "stream"),
            Implementation::Test { inputs, .. } => (*inputs, 0, "test"),
            Implementation::Function { inputs, .. } => (*inputs, 0, "function"),
        }
    }
}

/// A stream file's declaration does not match the registered implementations.
#[derive(Debug, Clone, PartialEq)]
pub struct BindError {
    /// `file:line:column` of the declaration.
    pub location: String,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for BindError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.location, self.message)
    }
}

impl std::error::Error for BindError {}

/// Named implementations, bound to a stream file by [`Registry::check`].
pub struct Registry<V> {
    entries: BTreeMap<String, Implementation<V>>,
}

impl<V> Default for Registry<V> {
    fn default() -> Self {
        Registry {
            entries: BTreeMap::new(),
        }
    }
}

impl<V> Registry<V> {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers a generator stream.
    pub fn stream(
        &mut self,
        name: &str,
        inputs: usize,
        outputs: usize,
        make: impl Fn(&Call<'_, V>) -> Instantiated<V> + Send + Sync + 'static,
    ) -> &mut Self {
        self.entries.insert(
            name.to_lowercase(),
            Implementation::Stream {
                inputs,
                outputs,
                make: Box::new(make),
            },
        );
        self
    }

    /// Registers a test.
    pub fn test(
        &mut self,
        name: &str,
        inputs: usize,
        test: impl Fn(&str, &[Object<V>]) -> Result<bool, StreamError> + Send + Sync + 'static,
    ) -> &mut Self {
        self.entries.insert(
            name.to_lowercase(),
            Implementation::Test {
                inputs,
                test: Box::new(test),
            },
        );
        self
    }

    /// Registers a cost function.
    pub fn function(
        &mut self,
        name: &str,
        inputs: usize,
        eval: impl Fn(&[Object<V>]) -> f64 + Send + Sync + 'static,
    ) -> &mut Self {
        self.entries.insert(
            name.to_lowercase(),
            Implementation::Function {
                inputs,
                eval: Box::new(eval),
            },
        );
        self
    }

    /// The implementation registered under `name`.
    pub fn get(&self, name: &str) -> Option<&Implementation<V>> {
        self.entries.get(name)
    }

    /// Checks that every stream, predicate and function the file declares has an
    /// implementation of the same kind and arity. Returns every mismatch.
    pub fn check(&self, file: &StreamFile) -> Result<(), Vec<BindError>> {
        let mut errors = Vec::new();
        let mut expect = |name: &str, span, inputs: usize, outputs: usize, kind: &str| {
            let location = file.source.location(span);
            match self.entries.get(name) {
                None => errors.push(BindError {
                    location,
                    message: format!("{kind} `{name}` is declared but has no implementation"),
                }),
                Some(imp) => {
                    let (i, o, k) = imp.shape();
                    if k != kind || i != inputs || o != outputs {
                        errors.push(BindError {
                            location,
                            message: format!(
                                "{kind} `{name}` is declared with {inputs} input(s) and {outputs} \
                                 output(s), its implementation is a {k} with {i} and {o}"
                            ),
                        });
                    }
                }
            }
        };
        for s in &file.streams {
            let kind = if s.is_test() { "test" } else { "stream" };
            expect(&s.name.text, s.span, s.inputs.len(), s.outputs.len(), kind);
        }
        for p in &file.predicates {
            expect(&p.head.predicate.text, p.span, p.head.args.len(), 0, "test");
        }
        for f in &file.functions {
            expect(
                &f.head.predicate.text,
                f.span,
                f.head.args.len(),
                0,
                "function",
            );
        }
        if errors.is_empty() {
            Ok(())
        } else {
            Err(errors)
        }
    }
}
