//! WGSL's uniformity analysis (WGSL § 15.2 "Uniformity") over naga's IR, the check a browser's
//! WGSL compiler makes and naga 31 leaves out for the fragment stage's derivatives.
//!
//! Some built-ins must only be called from uniform control flow: the derivatives (`dpdx`, `dpdy`,
//! `fwidth` and their Coarse and Fine forms), the implicit-LOD samples (`textureSample`,
//! `textureSampleBias`, `textureSampleCompare`), the barriers (`workgroupBarrier`,
//! `storageBarrier`, `textureBarrier`) and `workgroupUniformLoad`, whose pointer must be uniform
//! too. The analysis follows the specification: each function becomes a graph whose nodes are
//! points of control flow and values, an edge meaning "is uniform only if"; a function fails when
//! a node that must be uniform reaches the node "may be non-uniform". Functions are summarised
//! by tags (must its callers be in uniform control flow, which parameters must be uniform, is its
//! result non-uniform) that their call sites use. Every function of the module is analysed,
//! called or not, as Chromium's compiler (Tint) does.
//!
//! Sources of non-uniformity: entry-point inputs other than `workgroup_id` and `num_workgroups`
//! (a struct input is non-uniform when any member is), loads from mutable module-scope variables
//! (private, workgroup, read_write storage), atomics, `textureLoad` of read_write storage
//! textures, and the results of derivatives and implicit-LOD samples.
//!
//! naga's IR is not WGSL's syntax; where they differ the analysis reads the IR as Tint reads the
//! source:
//! - `a && b` and `a || b` arrive as an `if` on `a` storing `b` into a temporary: the same graph
//!   as the specification's rule (`b` is evaluated in control flow that depends on `a`).
//! - `for` and `while` arrive as `loop` with `if !cond { break; }`, which is the specification's
//!   own desugaring.
//! - A `var` whose initializer is a constant is initialised at the function's start (outside
//!   loops); its value is uniform either way, and every use joins the control flow it is in.
//! - A `let` of a pointer is the pointer expression itself, so loads and stores reach the
//!   variable they address directly.
//! - Diagnostic filters: naga keeps the module's `diagnostic(...)` directives and functions'
//!   `@diagnostic` attributes, which this analysis honours for `derivative_uniformity` (only an
//!   error-severity requirement refuses a shader, as in a browser); naga 31 does not parse
//!   statement-level `@diagnostic` attributes, so such shaders never reach this analysis.

use naga::diagnostic_filter::{
    DiagnosticFilterNode, FilterableTriggeringRule, Severity, StandardFilterableTriggeringRule,
};
use naga::{
    AddressSpace, Arena, Barrier, Binding, Block, BuiltIn, Expression, Function, Handle,
    ImageClass, ImageQuery, Module, SampleLevel, Span, Statement, StorageAccess, TypeInner,
};

/// A uniformity failure: the built-in call that needs uniform control flow (or the argument that
/// needs a uniform value), what it is, and notes on why the analysis cannot prove it uniform.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformityError {
    pub span: Span,
    pub message: String,
    /// Further places, each with what happens there, in the order a reader follows them.
    pub notes: Vec<(Span, String)>,
}

/// Run the analysis over every function and entry point of a validated `module`.
pub fn check(module: &Module) -> Result<(), UniformityError> {
    // naga orders functions so that a function only calls those before it, as the analysis
    // needs (callees' tags first).
    let mut tags: Vec<Tags> = Vec::with_capacity(module.functions.len());
    for (_, fun) in module.functions.iter() {
        let name = fun.name.clone().unwrap_or_default();
        tags.push(Analysis::new(module, fun, name, false, &tags).run()?);
    }
    for ep in &module.entry_points {
        Analysis::new(module, &ep.function, ep.name.clone(), true, &tags).run()?;
    }
    Ok(())
}

/// The rule's text for errors.
pub const RULE: &str = "WGSL uniformity analysis (§ 15.2 Uniformity): derivatives, implicit-LOD \
                        texture samples (textureSample, textureSampleBias, textureSampleCompare) \
                        and barriers must only be called from uniform control flow";

/// A built-in that needs uniform control flow, where it is called and in which function.
#[derive(Debug, Clone)]
struct Trigger {
    builtin: &'static str,
    span: Span,
    function: String,
}

/// Why a node must be uniform: a built-in's call (or a call of a function that needs it), or an
/// argument a callee needs uniform.
#[derive(Debug, Clone)]
enum Requirement {
    Builtin(Trigger),
    CallSite {
        callee: String,
        span: Span,
        trigger: Trigger,
    },
    Argument {
        callee: String,
        parameter: String,
        span: Span,
        trigger: Trigger,
    },
}

impl Requirement {
    /// Where it is required, for choosing the first in the source.
    fn span(&self) -> Span {
        match self {
            Requirement::Builtin(t) => t.span,
            Requirement::CallSite { span, .. } | Requirement::Argument { span, .. } => *span,
        }
    }
}

/// What a function's callers must know of it (the specification's function, call-site and
/// parameter tags).
#[derive(Debug, Clone, Default)]
struct Tags {
    /// The function must be called from uniform control flow, for this built-in inside it.
    call_site: Option<Trigger>,
    return_non_uniform: bool,
    params: Vec<ParamTags>,
}

#[derive(Debug, Clone, Default)]
struct ParamTags {
    /// The argument must be uniform (its value, or for a pointer the value it points to).
    required: Option<(Part, Trigger)>,
    /// The return value is uniform only if the argument is.
    returned: Option<Part>,
    /// For a pointer: the pointed-to value may be non-uniform after the call.
    pointer_may_become_non_uniform: bool,
    /// For a pointer: the arguments whose value / pointed-to value the pointed-to value after
    /// the call depends on.
    output_from_values: Vec<usize>,
    output_from_contents: Vec<usize>,
}

/// Which part of an argument a tag is about.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Part {
    Value,
    Contents,
}

/// Statement behaviours (WGSL § 9.7): the ways control can leave a statement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Behaviors(u8);

impl Behaviors {
    const NEXT: Behaviors = Behaviors(1);
    const BREAK: Behaviors = Behaviors(2);
    const CONTINUE: Behaviors = Behaviors(4);
    const RETURN: Behaviors = Behaviors(8);

    fn has(self, b: Behaviors) -> bool {
        self.0 & b.0 != 0
    }
    fn with(self, b: Behaviors) -> Behaviors {
        Behaviors(self.0 | b.0)
    }
    fn without(self, b: Behaviors) -> Behaviors {
        Behaviors(self.0 & !b.0)
    }
}

fn block_behaviors(block: &Block) -> Behaviors {
    let mut b = Behaviors::NEXT;
    for stmt in block.iter() {
        let s = statement_behaviors(stmt);
        b = b.without(Behaviors::NEXT).with(s);
        if !s.has(Behaviors::NEXT) {
            break;
        }
    }
    b
}

fn statement_behaviors(stmt: &Statement) -> Behaviors {
    match stmt {
        Statement::Block(b) => block_behaviors(b),
        Statement::If { accept, reject, .. } => {
            block_behaviors(accept).with(block_behaviors(reject))
        }
        Statement::Switch { cases, .. } => {
            // A case that falls through is one selector of the next case's clause (`case 1, 2:`).
            let all = cases
                .iter()
                .filter(|c| !c.fall_through)
                .fold(Behaviors(0), |b, c| b.with(block_behaviors(&c.body)));
            if all.has(Behaviors::BREAK) {
                all.with(Behaviors::NEXT).without(Behaviors::BREAK)
            } else {
                all
            }
        }
        Statement::Loop {
            body,
            continuing,
            break_if,
        } => {
            let mut all = block_behaviors(body).with(block_behaviors(continuing));
            if break_if.is_some() {
                all = all.with(Behaviors::BREAK);
            }
            if all.has(Behaviors::BREAK) {
                all.with(Behaviors::NEXT)
                    .without(Behaviors::BREAK)
                    .without(Behaviors::CONTINUE)
            } else {
                all.without(Behaviors::CONTINUE).without(Behaviors::NEXT)
            }
        }
        Statement::Break => Behaviors::BREAK,
        Statement::Continue => Behaviors::CONTINUE,
        Statement::Return { .. } => Behaviors::RETURN,
        // `discard` demotes the invocation to a helper: execution goes on (WGSL § 9.4.11).
        _ => Behaviors::NEXT,
    }
}

type Node = usize;
/// Every node that must be uniform has an edge from here.
const REQUIRED: Node = 0;
const MAY_BE_NON_UNIFORM: Node = 1;
/// The control flow at the function's start.
const CF_START: Node = 2;
/// Constants, overrides and the addresses of variables: uniform, no edges.
const UNIFORM: Node = 3;

/// What a node stands for, for the notes of an error.
#[derive(Debug, Clone)]
enum Label {
    /// Control flow branches on this value here.
    Branch,
    /// A value that may be non-uniform comes from here.
    Source(String),
}

#[derive(Default)]
struct Graph {
    edges: Vec<Vec<Node>>,
    labels: Vec<Option<(Span, Label)>>,
}

impl Graph {
    fn node(&mut self, to: &[Node]) -> Node {
        self.edges.push(to.to_vec());
        self.labels.push(None);
        self.edges.len() - 1
    }
    fn labelled(&mut self, to: &[Node], span: Span, label: Label) -> Node {
        let n = self.node(to);
        self.labels[n] = Some((span, label));
        n
    }
    fn edge(&mut self, from: Node, to: Node) {
        if !self.edges[from].contains(&to) {
            self.edges[from].push(to);
        }
    }
    /// A value that may be non-uniform, from `span`.
    fn source(&mut self, span: Span, what: String) -> Node {
        self.labelled(&[MAY_BE_NON_UNIFORM], span, Label::Source(what))
    }
    /// The nodes reachable from `from`, each with the node it was first reached from.
    fn reach(&self, from: Node) -> Vec<Option<Node>> {
        let mut parent = vec![None; self.edges.len()];
        parent[from] = Some(from);
        let mut queue = std::collections::VecDeque::from([from]);
        while let Some(n) = queue.pop_front() {
            for &t in &self.edges[n] {
                if parent[t].is_none() {
                    parent[t] = Some(n);
                    queue.push_back(t);
                }
            }
        }
        parent
    }
}

/// Where a pointer leads: a function-scope variable or pointer parameter (a slot whose value
/// the analysis follows statement by statement), or a module-scope variable.
enum Root {
    Slot(usize),
    Global(Handle<naga::GlobalVariable>),
    Unknown,
}

/// An enclosing loop or switch, for `break` and `continue`.
struct Construct {
    is_loop: bool,
    /// Per slot, the node of its value at the start of an iteration (loops only).
    entry: Vec<Node>,
    /// Per slot, the node of its value on leaving (created by the first `break`).
    exit: Vec<Option<Node>>,
}

struct Analysis<'a> {
    module: &'a Module,
    fun: &'a Function,
    name: String,
    is_entry_point: bool,
    callees: &'a [Tags],
    graph: Graph,
    /// Value node of each expression once evaluated.
    values: Vec<Option<Node>>,
    /// Per parameter: its value node, and for pointers the nodes of the pointed-to value on
    /// entry and on return.
    params: Vec<Node>,
    contents_in: Vec<Option<Node>>,
    contents_out: Vec<Option<Node>>,
    value_return: Node,
    requirements: Vec<(Node, Requirement)>,
    constructs: Vec<Construct>,
    derivative_severity: Severity,
}

impl<'a> Analysis<'a> {
    fn new(
        module: &'a Module,
        fun: &'a Function,
        name: String,
        is_entry_point: bool,
        callees: &'a [Tags],
    ) -> Self {
        let mut graph = Graph::default();
        for _ in [REQUIRED, MAY_BE_NON_UNIFORM, CF_START, UNIFORM] {
            graph.node(&[]);
        }
        let params = fun.arguments.iter().map(|_| graph.node(&[])).collect();
        let pointer = |a: &naga::FunctionArgument| {
            !is_entry_point && matches!(module.types[a.ty].inner, TypeInner::Pointer { .. })
        };
        let contents_in = fun
            .arguments
            .iter()
            .map(|a| pointer(a).then(|| graph.node(&[])))
            .collect();
        let contents_out = fun
            .arguments
            .iter()
            .map(|a| pointer(a).then(|| graph.node(&[])))
            .collect();
        let value_return = graph.node(&[]);
        let filters = fun.diagnostic_filter_leaf.or(module.diagnostic_filter_leaf);
        Analysis {
            module,
            fun,
            name,
            is_entry_point,
            callees,
            graph,
            values: vec![None; fun.expressions.len()],
            params,
            contents_in,
            contents_out,
            value_return,
            requirements: Vec::new(),
            constructs: Vec::new(),
            derivative_severity: derivative_uniformity_severity(
                filters,
                &module.diagnostic_filters,
            ),
        }
    }

    fn slot_count(&self) -> usize {
        self.fun.local_variables.len() + self.fun.arguments.len()
    }

    fn run(mut self) -> Result<Tags, UniformityError> {
        // Variables start uniform (a constant or the zero value); pointer parameters point to
        // what the caller passed.
        let mut state = vec![UNIFORM; self.slot_count()];
        let locals = self.fun.local_variables.len();
        for (i, c) in self.contents_in.iter().enumerate() {
            if let Some(c) = c {
                state[locals + i] = *c;
            }
        }
        let body = &self.fun.body;
        self.block(CF_START, body, &mut state);
        if block_behaviors(body).has(Behaviors::NEXT) {
            self.pointer_outputs(&state);
        }
        self.tags()
    }

    /// The tags, or the error when a node that must be uniform may not be.
    fn tags(&self) -> Result<Tags, UniformityError> {
        let required = self.graph.reach(REQUIRED);
        if required[MAY_BE_NON_UNIFORM].is_some() {
            return Err(self.error());
        }
        // The first requirement (in the source) that reaches `node`, as the trigger to report.
        let trigger_reaching = |node: Node| {
            self.in_source_order()
                .into_iter()
                .find(|(from, _)| self.graph.reach(*from)[node].is_some())
                .map(|(_, r)| innermost(r))
        };
        let mut tags = Tags {
            call_site: required[CF_START]
                .is_some()
                .then(|| trigger_reaching(CF_START))
                .flatten(),
            ..Tags::default()
        };
        let returned = self.graph.reach(self.value_return);
        tags.return_non_uniform = returned[MAY_BE_NON_UNIFORM].is_some();
        let part_in = |reached: &[Option<Node>], i: usize| {
            if self.contents_in[i].is_some_and(|c| reached[c].is_some()) {
                Some(Part::Contents)
            } else if reached[self.params[i]].is_some() {
                Some(Part::Value)
            } else {
                None
            }
        };
        for i in 0..self.params.len() {
            let mut p = ParamTags {
                required: part_in(&required, i).and_then(|part| {
                    let node = match part {
                        Part::Contents => self.contents_in[i].unwrap(),
                        Part::Value => self.params[i],
                    };
                    trigger_reaching(node).map(|t| (part, t))
                }),
                returned: part_in(&returned, i),
                ..ParamTags::default()
            };
            if let Some(out) = self.contents_out[i] {
                let reached = self.graph.reach(out);
                p.pointer_may_become_non_uniform = reached[MAY_BE_NON_UNIFORM].is_some();
                for j in 0..self.params.len() {
                    match part_in(&reached, j) {
                        Some(Part::Contents) => p.output_from_contents.push(j),
                        Some(Part::Value) => p.output_from_values.push(j),
                        None => {}
                    }
                }
            }
            tags.params.push(p);
        }
        Ok(tags)
    }

    fn in_source_order(&self) -> Vec<(Node, &Requirement)> {
        let mut r: Vec<_> = self.requirements.iter().map(|(n, r)| (*n, r)).collect();
        r.sort_by_key(|(_, r)| r.span().to_range().map_or(usize::MAX, |r| r.start));
        r
    }

    /// The error for the first requirement (in the source) that may be non-uniform: the built-in
    /// that needs uniformity, then where control flow (or the value) depends on a possibly
    /// non-uniform value, and where that value comes from.
    fn error(&self) -> UniformityError {
        let (from, requirement) = self
            .in_source_order()
            .into_iter()
            .find(|(from, _)| self.graph.reach(*from)[MAY_BE_NON_UNIFORM].is_some())
            .expect("a requirement reaches MayBeNonUniform");
        let trigger = innermost(requirement);
        let mut notes = Vec::new();
        if trigger.function != self.name {
            let (span, how) = match requirement {
                Requirement::CallSite { callee, span, .. } => {
                    (*span, format!("called by '{callee}' from '{}'", self.name))
                }
                Requirement::Argument {
                    callee,
                    parameter,
                    span,
                    ..
                } => (
                    *span,
                    format!(
                        "'{callee}' needs a uniform value for its parameter '{parameter}', \
                         passed here a possibly non-uniform value"
                    ),
                ),
                Requirement::Builtin(_) => unreachable!("a built-in is in this function"),
            };
            notes.push((span, how));
        } else if let Requirement::Argument { span, .. } = requirement {
            notes.push((
                *span,
                "a possibly non-uniform value passed here".to_string(),
            ));
        }
        // The path from the requirement to MayBeNonUniform: the first branch on it and the
        // last labelled source before it.
        let parent = self.graph.reach(from);
        let mut path = vec![MAY_BE_NON_UNIFORM];
        let mut n = MAY_BE_NON_UNIFORM;
        while n != from {
            n = parent[n].expect("on the path");
            path.push(n);
        }
        path.reverse();
        let labels: Vec<&(Span, Label)> = path
            .iter()
            .filter_map(|&n| self.graph.labels[n].as_ref())
            .collect();
        if let Some((span, _)) = labels.iter().find(|(_, l)| matches!(l, Label::Branch)) {
            notes.push((
                *span,
                "control flow depends on a possibly non-uniform value".to_string(),
            ));
        }
        if let Some((span, Label::Source(what))) = labels
            .iter()
            .rev()
            .find(|(_, l)| matches!(l, Label::Source(_)))
        {
            notes.push((*span, what.clone()));
        }
        UniformityError {
            span: trigger.span,
            message: format!(
                "'{}' must only be called from uniform control flow",
                trigger.builtin
            ),
            notes,
        }
    }

    /// At a return (or the end of the body): what the pointer parameters point to now.
    fn pointer_outputs(&mut self, state: &[Node]) {
        let locals = self.fun.local_variables.len();
        for i in 0..self.params.len() {
            if let Some(out) = self.contents_out[i] {
                self.graph.edge(out, state[locals + i]);
            }
        }
    }

    fn require(&mut self, node: Node, requirement: Requirement) {
        self.graph.edge(REQUIRED, node);
        self.requirements.push((node, requirement));
    }

    fn block(&mut self, mut cf: Node, block: &Block, state: &mut Vec<Node>) -> Node {
        for (stmt, span) in block.span_iter() {
            cf = self.statement(cf, stmt, *span, state);
            if !statement_behaviors(stmt).has(Behaviors::NEXT) {
                break; // what follows is unreachable
            }
        }
        cf
    }

    fn statement(&mut self, cf: Node, stmt: &Statement, span: Span, state: &mut Vec<Node>) -> Node {
        match stmt {
            Statement::Emit(range) => {
                for h in range.clone() {
                    let v = self.evaluate(h, cf, state);
                    self.values[h.index()] = Some(v);
                }
                cf
            }
            Statement::Block(b) => self.block(cf, b, state),
            Statement::If {
                condition,
                accept,
                reject,
            } => {
                let v = self.branch(cf, *condition);
                let mut accepted = state.clone();
                let cf1 = self.block(v, accept, &mut accepted);
                let mut rejected = state.clone();
                let cf2 = self.block(v, reject, &mut rejected);
                let (a, r) = (
                    block_behaviors(accept).has(Behaviors::NEXT),
                    block_behaviors(reject).has(Behaviors::NEXT),
                );
                for i in 0..state.len() {
                    state[i] = match (a, r) {
                        (true, true) if accepted[i] == rejected[i] => accepted[i],
                        (true, true) => self.graph.node(&[accepted[i], rejected[i]]),
                        (true, false) => accepted[i],
                        (false, true) => rejected[i],
                        (false, false) => state[i],
                    };
                }
                self.after(cf, stmt, &[cf1, cf2])
            }
            Statement::Switch { selector, cases } => {
                let v = self.branch(cf, *selector);
                self.constructs.push(Construct {
                    is_loop: false,
                    entry: Vec::new(),
                    exit: vec![None; state.len()],
                });
                let mut ends = Vec::new();
                for case in cases {
                    let mut s = state.clone();
                    ends.push(self.block(v, &case.body, &mut s));
                    if !case.fall_through && block_behaviors(&case.body).has(Behaviors::NEXT) {
                        self.leave_construct(&s);
                    }
                }
                let construct = self.constructs.pop().expect("pushed above");
                self.take_exits(construct, state);
                self.after(cf, stmt, &ends)
            }
            Statement::Loop {
                body,
                continuing,
                break_if,
            } => {
                let start = self.graph.node(&[]);
                let entry: Vec<Node> = state.iter().map(|&v| self.graph.node(&[v])).collect();
                state.clone_from(&entry);
                self.constructs.push(Construct {
                    is_loop: true,
                    entry,
                    exit: vec![None; state.len()],
                });
                let mut end = self.block(start, body, state);
                let b = block_behaviors(body);
                if b.has(Behaviors::NEXT) || b.has(Behaviors::CONTINUE) {
                    end = self.block(end, continuing, state);
                    if let Some(c) = break_if {
                        let v = self.branch(end, *c);
                        self.leave_construct(state);
                        end = self.graph.node(&[v]);
                    }
                }
                self.graph.edge(start, end);
                self.graph.edge(start, cf);
                let construct = self.constructs.pop().expect("pushed above");
                for (i, &e) in construct.entry.iter().enumerate() {
                    if e != state[i] {
                        self.graph.edge(e, state[i]);
                    }
                }
                self.take_exits(construct, state);
                if statement_behaviors(stmt) == Behaviors::NEXT {
                    cf
                } else {
                    start
                }
            }
            Statement::Break => {
                self.leave_construct(state);
                cf
            }
            Statement::Continue => {
                if let Some(l) = self.constructs.iter().rev().find(|c| c.is_loop) {
                    let edges: Vec<(Node, Node)> = l
                        .entry
                        .iter()
                        .zip(state.iter())
                        .filter(|(e, v)| e != v)
                        .map(|(&e, &v)| (e, v))
                        .collect();
                    for (e, v) in edges {
                        self.graph.edge(e, v);
                    }
                }
                cf
            }
            Statement::Return { value } => {
                if let Some(v) = value {
                    let v = self.value(*v);
                    self.graph.edge(self.value_return, v);
                    self.graph.edge(self.value_return, cf);
                }
                self.pointer_outputs(state);
                cf
            }
            Statement::ControlBarrier(barrier) => {
                let call = self.graph.node(&[cf]);
                let trigger = self.trigger(barrier_name(*barrier), span);
                self.require(call, Requirement::Builtin(trigger));
                cf
            }
            Statement::Store { pointer, value } => {
                let (root, partial) = self.root(*pointer);
                if let Root::Slot(s) = root {
                    let v = self.value(*value);
                    let new = self.graph.node(&[cf, v]);
                    if partial {
                        // A partial store keeps the rest of the old value, and its indices.
                        let p = self.value(*pointer);
                        self.graph.edge(new, state[s]);
                        self.graph.edge(new, p);
                    }
                    state[s] = new;
                }
                cf
            }
            Statement::Atomic { result, .. } => {
                if let Some(r) = result {
                    let span = self.fun.expressions.get_span(*r);
                    let n = self
                        .graph
                        .source(span, "the result of an atomic may be non-uniform".into());
                    self.values[r.index()] = Some(n);
                }
                cf
            }
            Statement::WorkGroupUniformLoad { pointer, result } => {
                let call = self.graph.node(&[cf]);
                let trigger = self.trigger("workgroupUniformLoad", span);
                self.require(call, Requirement::Builtin(trigger.clone()));
                let p = self.value(*pointer);
                let arg = self.graph.node(&[cf, p]);
                self.require(arg, Requirement::Builtin(trigger));
                // The loaded value is uniform: the point of the built-in.
                let r = self.graph.node(&[call]);
                self.values[result.index()] = Some(r);
                cf
            }
            Statement::Call {
                function,
                arguments,
                result,
            } => self.call(cf, *function, arguments, *result, span, state),
            Statement::SubgroupBallot { result, .. }
            | Statement::SubgroupGather { result, .. }
            | Statement::SubgroupCollectiveOperation { result, .. }
            | Statement::SubgroupBallotFindBit { result, .. } => {
                // Subgroups need a capability WebGPU's baseline does not grant: naga refuses
                // them before this analysis. Their results are non-uniform.
                let span = self.fun.expressions.get_span(*result);
                let n = self
                    .graph
                    .source(span, "a subgroup operation's result".into());
                self.values[result.index()] = Some(n);
                cf
            }
            // No uniformity effect: discard (demote to helper), stores to images, memory-only
            // barriers and what WGSL's baseline cannot express.
            _ => cf,
        }
    }

    /// The control flow after an `if` or `switch` whose branches end in `ends`: back to the
    /// control flow before it when every branch goes on to the next statement, otherwise
    /// dependent on the branches.
    fn after(&mut self, cf: Node, stmt: &Statement, ends: &[Node]) -> Node {
        if statement_behaviors(stmt) == Behaviors::NEXT {
            cf
        } else {
            self.graph.node(ends)
        }
    }

    /// The control flow inside a branch on `condition`.
    fn branch(&mut self, cf: Node, condition: Handle<Expression>) -> Node {
        let v = self.value(condition);
        let span = self.fun.expressions.get_span(condition);
        self.graph.labelled(&[cf, v], span, Label::Branch)
    }

    /// A `break` (or the end of a switch case): the variables' values leave the innermost
    /// loop or switch.
    fn leave_construct(&mut self, state: &[Node]) {
        let Some(c) = self.constructs.last_mut() else {
            return;
        };
        let mut new_edges = Vec::new();
        for (i, &v) in state.iter().enumerate() {
            let e = *c.exit[i].get_or_insert_with(|| self.graph.node(&[]));
            new_edges.push((e, v));
        }
        for (e, v) in new_edges {
            self.graph.edge(e, v);
        }
    }

    /// After a loop or switch: each variable's value is the join of its values at the exits.
    fn take_exits(&mut self, construct: Construct, state: &mut [Node]) {
        for (i, e) in construct.exit.into_iter().enumerate() {
            if let Some(e) = e {
                state[i] = e;
            }
        }
    }

    fn trigger(&self, builtin: &'static str, span: Span) -> Trigger {
        Trigger {
            builtin,
            span,
            function: self.name.clone(),
        }
    }

    /// A call of a user function: its arguments, its tags' requirements and effects.
    fn call(
        &mut self,
        cf: Node,
        function: Handle<Function>,
        arguments: &[Handle<Expression>],
        result: Option<Handle<Expression>>,
        span: Span,
        state: &mut [Node],
    ) -> Node {
        let module = self.module;
        let callee = &module.functions[function];
        let callee_name = callee.name.clone().unwrap_or_default();
        let tags = self
            .callees
            .get(function.index())
            .cloned()
            .unwrap_or_else(|| {
                // naga's order puts callees first; were it not so, assume the worst of the callee.
                Tags {
                    return_non_uniform: true,
                    params: vec![
                        ParamTags {
                            pointer_may_become_non_uniform: true,
                            ..ParamTags::default()
                        };
                        arguments.len()
                    ],
                    ..Tags::default()
                }
            });
        let mut args = Vec::new();
        let mut contents = Vec::new();
        for (i, &a) in arguments.iter().enumerate() {
            let v = self.value(a);
            let arg = self.graph.node(&[cf, v]);
            args.push(arg);
            let is_pointer = callee
                .arguments
                .get(i)
                .is_some_and(|p| matches!(module.types[p.ty].inner, TypeInner::Pointer { .. }));
            contents.push(is_pointer.then(|| {
                let c = self.contents(a, state);
                self.graph.node(&[c, arg])
            }));
        }
        let call = self.graph.node(&[cf]);
        let result_node = if tags.return_non_uniform {
            self.graph.labelled(
                &[call, MAY_BE_NON_UNIFORM],
                span,
                Label::Source(format!(
                    "the return value of '{callee_name}' may be non-uniform"
                )),
            )
        } else {
            self.graph.node(&[call])
        };
        for (i, p) in tags.params.iter().enumerate().take(args.len()) {
            let part_node = |part: Part| match part {
                Part::Value => Some(args[i]),
                Part::Contents => contents[i],
            };
            if let Some((part, trigger)) = &p.required {
                if let Some(n) = part_node(*part) {
                    let parameter = callee.arguments[i].name.clone().unwrap_or_default();
                    self.require(
                        n,
                        Requirement::Argument {
                            callee: callee_name.clone(),
                            parameter,
                            span: self.fun.expressions.get_span(arguments[i]),
                            trigger: trigger.clone(),
                        },
                    );
                }
            }
            if let Some(n) = p.returned.and_then(part_node) {
                self.graph.edge(result_node, n);
            }
            if contents[i].is_some() {
                let out = if p.pointer_may_become_non_uniform {
                    self.graph.labelled(
                        &[MAY_BE_NON_UNIFORM],
                        self.fun.expressions.get_span(arguments[i]),
                        Label::Source(format!(
                            "the value pointed to may become non-uniform in '{callee_name}'"
                        )),
                    )
                } else {
                    let mut to = vec![call];
                    to.extend(p.output_from_values.iter().filter_map(|&j| args.get(j)));
                    to.extend(
                        p.output_from_contents
                            .iter()
                            .filter_map(|&j| contents.get(j).copied().flatten()),
                    );
                    self.graph.node(&to)
                };
                if let (Root::Slot(s), _) = self.root(arguments[i]) {
                    state[s] = out;
                }
            }
        }
        if let Some(trigger) = tags.call_site {
            self.require(
                call,
                Requirement::CallSite {
                    callee: callee_name,
                    span,
                    trigger,
                },
            );
        }
        if let Some(r) = result {
            self.values[r.index()] = Some(result_node);
        }
        cf
    }

    /// The value node of an expression: evaluated already, or one that needs no evaluation
    /// (constants, arguments, the addresses of variables, and the constant and override
    /// expressions naga does not emit, built of those).
    fn value(&mut self, h: Handle<Expression>) -> Node {
        if let Some(v) = self.values[h.index()] {
            return v;
        }
        let fun = self.fun;
        let span = fun.expressions.get_span(h);
        let v = match fun.expressions[h] {
            Expression::FunctionArgument(i) => self.argument(i as usize, span),
            Expression::Literal(_)
            | Expression::Constant(_)
            | Expression::Override(_)
            | Expression::ZeroValue(_)
            | Expression::GlobalVariable(_)
            | Expression::LocalVariable(_) => UNIFORM,
            // Loads, samples and the results of statements are evaluated before use in valid
            // IR; were one not, it is taken as non-uniform.
            Expression::Load { .. }
            | Expression::ImageSample { .. }
            | Expression::ImageLoad { .. }
            | Expression::Derivative { .. }
            | Expression::CallResult(_)
            | Expression::AtomicResult { .. }
            | Expression::WorkGroupUniformLoadResult { .. }
            | Expression::SubgroupBallotResult
            | Expression::SubgroupOperationResult { .. }
            | Expression::RayQueryProceedResult => self
                .graph
                .source(span, "a value the analysis did not see evaluated".into()),
            // Operators on constants and overrides: as evaluated in uniform control flow.
            _ => self.evaluate(h, UNIFORM, &[]),
        };
        self.values[h.index()] = Some(v);
        v
    }

    /// A parameter's value node; an entry point's inputs other than `workgroup_id` and
    /// `num_workgroups` may be non-uniform (a struct when any member may).
    fn argument(&mut self, i: usize, span: Span) -> Node {
        if !self.is_entry_point {
            return self.params[i];
        }
        let (fun, module) = (self.fun, self.module);
        let arg = &fun.arguments[i];
        let uniform_builtin = |b: &Option<Binding>| {
            matches!(
                b,
                Some(Binding::BuiltIn(
                    BuiltIn::WorkGroupId | BuiltIn::NumWorkGroups
                ))
            )
        };
        let uniform = match (&arg.binding, &module.types[arg.ty].inner) {
            (None, TypeInner::Struct { members, .. }) => {
                members.iter().all(|m| uniform_builtin(&m.binding))
            }
            (b, _) => uniform_builtin(b),
        };
        if uniform {
            return UNIFORM;
        }
        let kind = match &arg.binding {
            Some(Binding::BuiltIn(b)) => format!("builtin {}", builtin_name(b)),
            Some(Binding::Location { .. }) => "user-defined input".to_string(),
            None => "input".to_string(),
        };
        let name = arg.name.clone().unwrap_or_default();
        self.graph.source(
            span,
            format!("{kind} '{name}' of '{}' may be non-uniform", self.name),
        )
    }

    /// The value node of expression `h`, evaluated by an `Emit` in control flow `cf`.
    fn evaluate(&mut self, h: Handle<Expression>, cf: Node, state: &[Node]) -> Node {
        let fun = self.fun;
        let span = fun.expressions.get_span(h);
        let mut operands: Vec<Handle<Expression>> = Vec::new();
        match fun.expressions[h] {
            Expression::Load { pointer } => {
                let p = self.value(pointer);
                let c = self.contents(pointer, state);
                return self.graph.node(&[cf, p, c]);
            }
            Expression::ImageSample {
                image,
                sampler,
                gather,
                coordinate,
                array_index,
                offset,
                level,
                depth_ref,
                clamp_to_edge: _,
            } => {
                for e in [
                    Some(image),
                    Some(sampler),
                    Some(coordinate),
                    array_index,
                    offset,
                    depth_ref,
                ]
                .into_iter()
                .flatten()
                {
                    operands.push(e);
                }
                match level {
                    SampleLevel::Exact(e) | SampleLevel::Bias(e) => operands.push(e),
                    SampleLevel::Gradient { x, y } => {
                        operands.push(x);
                        operands.push(y);
                    }
                    SampleLevel::Auto | SampleLevel::Zero => {}
                }
                let builtin = match (gather, level, depth_ref) {
                    (None, SampleLevel::Auto, None) => Some("textureSample"),
                    (None, SampleLevel::Bias(_), _) => Some("textureSampleBias"),
                    (None, SampleLevel::Auto, Some(_)) => Some("textureSampleCompare"),
                    _ => None,
                };
                if let Some(builtin) = builtin {
                    return self.derivative_builtin(builtin, span, cf);
                }
            }
            Expression::Derivative { axis, ctrl, expr } => {
                let _ = expr;
                return self.derivative_builtin(derivative_name(axis, ctrl), span, cf);
            }
            Expression::ImageLoad {
                image,
                coordinate,
                array_index,
                sample,
                level,
            } => {
                if self.is_read_write_storage_texture(image) {
                    return self.graph.source(
                        span,
                        "textureLoad of a read_write storage texture may be non-uniform".into(),
                    );
                }
                for e in [Some(image), Some(coordinate), array_index, sample, level]
                    .into_iter()
                    .flatten()
                {
                    operands.push(e);
                }
            }
            Expression::ImageQuery { image, query } => {
                operands.push(image);
                if let ImageQuery::Size { level: Some(l) } = query {
                    operands.push(l);
                }
            }
            Expression::Compose { ref components, .. } => operands.extend(components),
            Expression::Access { base, index } => {
                operands.push(base);
                operands.push(index);
            }
            Expression::AccessIndex { base: e, .. }
            | Expression::Splat { value: e, .. }
            | Expression::Swizzle { vector: e, .. }
            | Expression::Unary { expr: e, .. }
            | Expression::As { expr: e, .. }
            | Expression::Bitcast { expr: e, .. }
            | Expression::ArrayLength(e)
            | Expression::Relational { argument: e, .. } => operands.push(e),
            Expression::Binary { left, right, .. } => {
                operands.push(left);
                operands.push(right);
            }
            Expression::Select {
                condition,
                accept,
                reject,
            } => operands.extend([condition, accept, reject]),
            Expression::Math {
                arg,
                arg1,
                arg2,
                arg3,
                ..
            } => operands.extend([Some(arg), arg1, arg2, arg3].into_iter().flatten()),
            Expression::Literal(_)
            | Expression::Constant(_)
            | Expression::Override(_)
            | Expression::ZeroValue(_)
            | Expression::FunctionArgument(_)
            | Expression::GlobalVariable(_)
            | Expression::LocalVariable(_) => return self.value(h),
            _ => {
                return self.graph.source(
                    span,
                    "a value of an operation outside WGSL's baseline may be non-uniform".into(),
                )
            }
        }
        let mut to = vec![cf];
        for e in operands {
            to.push(self.value(e));
        }
        self.graph.node(&to)
    }

    /// A derivative or implicit-LOD sample: its call must be in uniform control flow (when the
    /// `derivative_uniformity` diagnostic is an error, its default) and its result may be
    /// non-uniform.
    fn derivative_builtin(&mut self, builtin: &'static str, span: Span, cf: Node) -> Node {
        let call = self.graph.node(&[cf]);
        if self.derivative_severity == Severity::Error {
            let trigger = self.trigger(builtin, span);
            self.require(call, Requirement::Builtin(trigger));
        }
        self.graph.labelled(
            &[call, MAY_BE_NON_UNIFORM],
            span,
            Label::Source(format!(
                "the return value of '{builtin}' may be non-uniform"
            )),
        )
    }

    /// Where pointer `h` leads, and whether it addresses part of it only.
    fn root(&self, mut h: Handle<Expression>) -> (Root, bool) {
        let mut partial = false;
        loop {
            match self.fun.expressions[h] {
                Expression::Access { base, .. } | Expression::AccessIndex { base, .. } => {
                    h = base;
                    partial = true;
                }
                Expression::LocalVariable(l) => return (Root::Slot(l.index()), partial),
                Expression::FunctionArgument(i) if !self.is_entry_point => {
                    let slot = self.fun.local_variables.len() + i as usize;
                    return (Root::Slot(slot), partial);
                }
                Expression::GlobalVariable(g) => return (Root::Global(g), partial),
                _ => return (Root::Unknown, partial),
            }
        }
    }

    /// The node of the value pointer `h` points to now.
    fn contents(&mut self, h: Handle<Expression>, state: &[Node]) -> Node {
        match self.root(h).0 {
            Root::Slot(s) => state[s],
            Root::Global(g) => {
                let module = self.module;
                let var = &module.global_variables[g];
                let mutable = match var.space {
                    AddressSpace::Private | AddressSpace::WorkGroup => true,
                    AddressSpace::Storage { access } => access.contains(StorageAccess::STORE),
                    _ => false,
                };
                if !mutable {
                    return UNIFORM;
                }
                let kind = match var.space {
                    AddressSpace::Private => "module-scope private variable",
                    AddressSpace::WorkGroup => "workgroup variable",
                    _ => "read_write storage buffer",
                };
                let name = var.name.clone().unwrap_or_default();
                let span = self.fun.expressions.get_span(h);
                self.graph.source(
                    span,
                    format!("reading from {kind} '{name}' may result in a non-uniform value"),
                )
            }
            Root::Unknown => self.graph.source(
                self.fun.expressions.get_span(h),
                "a pointer's target".into(),
            ),
        }
    }

    fn is_read_write_storage_texture(&self, image: Handle<Expression>) -> bool {
        let ty = match self.fun.expressions[image] {
            Expression::GlobalVariable(g) => self.module.global_variables[g].ty,
            Expression::FunctionArgument(i) => self.fun.arguments[i as usize].ty,
            _ => return false,
        };
        matches!(
            self.module.types[ty].inner,
            TypeInner::Image { class: ImageClass::Storage { access, .. }, .. }
                if access.contains(StorageAccess::LOAD | StorageAccess::STORE)
        )
    }
}

/// The built-in whose requirement `r` comes from, however deep in callees.
fn innermost(r: &Requirement) -> Trigger {
    match r {
        Requirement::Builtin(t)
        | Requirement::CallSite { trigger: t, .. }
        | Requirement::Argument { trigger: t, .. } => t.clone(),
    }
}

/// A built-in input's WGSL name.
fn builtin_name(b: &BuiltIn) -> String {
    match b {
        BuiltIn::Position { .. } => "position".into(),
        BuiltIn::FrontFacing => "front_facing".into(),
        BuiltIn::SampleIndex => "sample_index".into(),
        BuiltIn::SampleMask => "sample_mask".into(),
        BuiltIn::VertexIndex => "vertex_index".into(),
        BuiltIn::InstanceIndex => "instance_index".into(),
        BuiltIn::GlobalInvocationId => "global_invocation_id".into(),
        BuiltIn::LocalInvocationId => "local_invocation_id".into(),
        BuiltIn::LocalInvocationIndex => "local_invocation_index".into(),
        other => format!("{other:?}"),
    }
}

fn barrier_name(b: Barrier) -> &'static str {
    if b.contains(Barrier::WORK_GROUP) {
        "workgroupBarrier"
    } else if b.contains(Barrier::STORAGE) {
        "storageBarrier"
    } else if b.contains(Barrier::TEXTURE) {
        "textureBarrier"
    } else {
        "subgroupBarrier"
    }
}

fn derivative_name(axis: naga::DerivativeAxis, ctrl: naga::DerivativeControl) -> &'static str {
    use naga::{DerivativeAxis as A, DerivativeControl as C};
    match (axis, ctrl) {
        (A::X, C::None) => "dpdx",
        (A::X, C::Coarse) => "dpdxCoarse",
        (A::X, C::Fine) => "dpdxFine",
        (A::Y, C::None) => "dpdy",
        (A::Y, C::Coarse) => "dpdyCoarse",
        (A::Y, C::Fine) => "dpdyFine",
        (A::Width, C::None) => "fwidth",
        (A::Width, C::Coarse) => "fwidthCoarse",
        (A::Width, C::Fine) => "fwidthFine",
    }
}

/// The severity of `derivative_uniformity` where the filters chain from `leaf` (the nearest
/// filter naming the rule wins; error when none does).
fn derivative_uniformity_severity(
    leaf: Option<Handle<DiagnosticFilterNode>>,
    arena: &Arena<DiagnosticFilterNode>,
) -> Severity {
    let rule =
        FilterableTriggeringRule::Standard(StandardFilterableTriggeringRule::DerivativeUniformity);
    let mut next = leaf;
    while let Some(h) = next {
        let node = &arena[h];
        if node.inner.triggering_rule == rule {
            return node.inner.new_severity;
        }
        next = node.parent;
    }
    Severity::Error
}

#[cfg(test)]
mod tests {
    use super::*;

    fn verdict(src: &str) -> Result<(), UniformityError> {
        let module = naga::front::wgsl::parse_str(src).expect("parses");
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .expect("valid for naga");
        check(&module)
    }

    const BINDINGS: &str = "@group(0) @binding(0) var t: texture_2d<f32>;\n\
                            @group(0) @binding(1) var s: sampler;\n";

    #[test]
    fn a_sample_under_an_if_on_the_position_is_refused_at_its_line() {
        let src = format!(
            "{BINDINGS}@fragment fn fs(@builtin(position) p: vec4f) -> @location(0) vec4f {{\n\
             \x20   if (p.x > 0.5) {{\n\
             \x20       return textureSample(t, s, p.xy);\n\
             \x20   }}\n\
             \x20   return vec4f(0.0);\n\
             }}\n"
        );
        let e = verdict(&src).unwrap_err();
        assert_eq!(
            e.message,
            "'textureSample' must only be called from uniform control flow"
        );
        assert_eq!(e.span.location(&src).line_number, 5);
        let notes: Vec<(u32, &str)> = e
            .notes
            .iter()
            .map(|(s, n)| (s.location(&src).line_number, n.as_str()))
            .collect();
        assert_eq!(notes[0].0, 4, "{notes:?}");
        assert!(notes[1].1.contains("'p' of 'fs'"), "{notes:?}");
    }

    #[test]
    fn a_sample_under_an_if_on_a_uniform_is_accepted() {
        let src = format!(
            "{BINDINGS}@group(0) @binding(2) var<uniform> u: vec4f;\n\
             @fragment fn fs(@location(0) uv: vec2f) -> @location(0) vec4f {{\n\
             \x20   if (u.x > 0.5) {{ return textureSample(t, s, uv); }}\n\
             \x20   return textureSampleLevel(t, s, uv, 0.0);\n\
             }}\n"
        );
        verdict(&src).unwrap();
    }

    #[test]
    fn control_flow_reconverges_after_an_if_without_return() {
        let src = format!(
            "{BINDINGS}@fragment fn fs(@location(0) uv: vec2f) -> @location(0) vec4f {{\n\
             \x20   var c = vec4f(0.0);\n\
             \x20   if (uv.x > 0.5) {{ c = vec4f(1.0); }}\n\
             \x20   return c + textureSample(t, s, uv);\n\
             }}\n"
        );
        verdict(&src).unwrap();
    }

    #[test]
    fn a_barrier_after_a_non_uniform_return_is_refused() {
        let src =
            "@compute @workgroup_size(64) fn main(@builtin(local_invocation_index) i: u32) {\n\
                   \x20   if (i > 3u) { return; }\n\
                   \x20   workgroupBarrier();\n\
                   }\n";
        let e = verdict(src).unwrap_err();
        assert!(e.message.contains("workgroupBarrier"), "{e:?}");
    }

    #[test]
    fn a_helper_that_samples_makes_its_non_uniform_call_refused() {
        let src = format!(
            "{BINDINGS}fn helper(uv: vec2f) -> vec4f {{ return textureSample(t, s, uv); }}\n\
             @fragment fn fs(@location(0) uv: vec2f) -> @location(0) vec4f {{\n\
             \x20   if (uv.x > 0.5) {{ return helper(uv); }}\n\
             \x20   return vec4f(0.0);\n\
             }}\n"
        );
        let e = verdict(&src).unwrap_err();
        assert_eq!(e.span.location(&src).line_number, 3);
        assert!(
            e.notes[0].1.contains("called by 'helper' from 'fs'"),
            "{e:?}"
        );
    }

    #[test]
    fn off_diagnostic_filter_lets_the_sample_pass() {
        let src = format!(
            "diagnostic(off, derivative_uniformity);\n{BINDINGS}\
             @fragment fn fs(@location(0) uv: vec2f) -> @location(0) vec4f {{\n\
             \x20   if (uv.x > 0.5) {{ return textureSample(t, s, uv); }}\n\
             \x20   return vec4f(0.0);\n\
             }}\n"
        );
        verdict(&src).unwrap();
    }
}
