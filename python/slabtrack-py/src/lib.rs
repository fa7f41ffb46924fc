//! The extension module `slabtrack._slabtrack` behind the Python package `slabtrack`
//! (python/slabtrack/): it translates and nothing else. Scenarios come in as a file, TOML text
//! or a dict and are built as `slabtrack solve` builds them ([`slabtrack_studies::case`]); a
//! passage's columns go out as numpy arrays and its summary as the dict `summary.json` has;
//! the studies are the plans of [`slabtrack_studies::allowable::Study`] and
//! [`slabtrack_studies::scope::Study`], their tasks and results plain dicts so that any
//! scheduler (dask) can ship them; typed refusals become the exception classes of
//! `slabtrack` (a parameter's carries its name as written). The GIL is released while a
//! passage runs.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use clap::{Args, FromArgMatches};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;
use slabtrack::{Coupled, Scenario, Summary};
use slabtrack_cli::allowable::AllowableArgs;
use slabtrack_cli::scope::{Pool, ScopeArgs};
use slabtrack_studies::case::{self, CaseError, Flags, Source};
use slabtrack_studies::indices::{Limits, Values};
use slabtrack_studies::report::RowSummary;
use slabtrack_studies::scope::{Boundary, Kind, PatternRun};
use slabtrack_studies::{Scheduler, allowable, scope};

pyo3::create_exception!(
    slabtrack,
    Error,
    pyo3::exceptions::PyException,
    "Every refusal and failure of slabtrack."
);
pyo3::create_exception!(
    slabtrack,
    ScenarioError,
    Error,
    "A scenario that could not be read."
);
pyo3::create_exception!(
    slabtrack,
    ParameterError,
    ScenarioError,
    "A parameter refused: `name` is the parameter as written; the message gives the value and the valid range."
);
pyo3::create_exception!(
    slabtrack,
    SolveError,
    Error,
    "A passage that failed (its assembly, the static equilibrium or a step)."
);
pyo3::create_exception!(
    slabtrack,
    StudyError,
    Error,
    "A study's request refused, or a plan used out of order."
);

/// The exception of a refused scenario: `ParameterError` (with `.name`, the parameter as
/// written) or `ScenarioError`.
fn case_error(py: Python<'_>, e: CaseError) -> PyErr {
    match e {
        CaseError::Parameter { name, message } => {
            let err = ParameterError::new_err(message);
            // The name travels as an attribute; setting it cannot fail on a fresh exception.
            let _ = err.value(py).setattr("name", name);
            err
        }
        CaseError::Scenario(m) | CaseError::Input(m) => ScenarioError::new_err(m),
    }
}

// ---------------------------------------------------------------------------------------------
// Python values <-> JSON values (numbers go through as f64 / i64: no text, no rounding).

fn to_py(py: Python<'_>, v: &Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::Null => py.None(),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any().unbind(),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.into_pyobject(py)?.into_any().unbind(),
            (_, Some(u), _) => u.into_pyobject(py)?.into_any().unbind(),
            (_, _, Some(f)) => PyFloat::new(py, f).into_any().unbind(),
            _ => py.None(),
        },
        Value::String(s) => PyString::new(py, s).into_any().unbind(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any().unbind()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any().unbind()
        }
    })
}

fn from_py(o: &Bound<'_, PyAny>) -> PyResult<Value> {
    if o.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = o.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if o.is_instance_of::<PyInt>() {
        if let Ok(i) = o.extract::<i64>() {
            return Ok(Value::from(i));
        }
        return Ok(Value::from(o.extract::<u64>()?));
    }
    if let Ok(f) = o.cast::<PyFloat>() {
        return Ok(serde_json::Number::from_f64(f.value()).map_or(Value::Null, Value::Number));
    }
    if let Ok(s) = o.cast::<PyString>() {
        return Ok(Value::String(s.extract::<String>()?));
    }
    if let Ok(d) = o.cast::<PyDict>() {
        let mut m = serde_json::Map::new();
        for (k, v) in d.iter() {
            m.insert(k.extract::<String>()?, from_py(&v)?);
        }
        return Ok(Value::Object(m));
    }
    if o.is_instance_of::<PyList>() || o.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for x in o.try_iter()? {
            a.push(from_py(&x?)?);
        }
        return Ok(Value::Array(a));
    }
    if let Ok(f) = o.extract::<f64>() {
        // numpy scalars and other numbers.
        return Ok(serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number));
    }
    Err(PyValueError::new_err(format!(
        "{}: not a plain value (None, bool, int, float, str, list, dict)",
        o.repr()?
    )))
}

/// A JSON value as TOML (a scenario given as a dict).
fn to_toml(name: &str, v: &Value) -> PyResult<toml::Value> {
    Ok(match v {
        Value::Bool(b) => toml::Value::Boolean(*b),
        Value::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64().unwrap_or(f64::NAN)),
        },
        Value::String(s) => toml::Value::String(s.clone()),
        Value::Array(a) => toml::Value::Array(
            a.iter()
                .map(|x| to_toml(name, x))
                .collect::<PyResult<Vec<_>>>()?,
        ),
        Value::Object(m) => {
            let mut t = toml::Table::new();
            for (k, x) in m {
                t.insert(k.clone(), to_toml(k, x)?);
            }
            toml::Value::Table(t)
        }
        Value::Null => {
            return Err(ScenarioError::new_err(format!(
                "scenario: {name} = None: a parameter needs a value"
            )));
        }
    })
}

/// A value of `set` as the text of a `NAME=VALUE` item: a float in Rust's shortest round-trip
/// form, so that the scenario gets the very number.
fn set_text(name: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(b.is_true().to_string());
    }
    if let Ok(s) = v.cast::<PyString>() {
        return s.extract::<String>();
    }
    if v.is_instance_of::<PyInt>() {
        return v.str()?.extract::<String>();
    }
    match v.extract::<f64>() {
        Ok(f) => Ok(format!("{f}")),
        Err(_) => Err(ParameterError::new_err(format!(
            "set {name}: {} is neither a number nor a text",
            v.repr()?
        ))),
    }
}

/// The `NAME=VALUE` items of a `set` dict (or list of such items), in their order.
fn set_items(set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(set) = set.filter(|s| !s.is_none()) else {
        return Ok(Vec::new());
    };
    if let Ok(d) = set.cast::<PyDict>() {
        return d
            .iter()
            .map(|(k, v)| {
                let k: String = k.extract()?;
                Ok(format!("{k}={}", set_text(&k, &v)?))
            })
            .collect();
    }
    set.try_iter()?
        .map(|item| item?.extract::<String>())
        .collect()
}

/// What the user gave as a scenario.
enum Given {
    Default,
    File(PathBuf),
    Toml(String),
}

fn given(py: Python<'_>, scenario: Option<&Bound<'_, PyAny>>) -> PyResult<Given> {
    let Some(s) = scenario.filter(|s| !s.is_none()) else {
        return Ok(Given::Default);
    };
    if let Ok(d) = s.cast::<PyDict>() {
        let toml::Value::Table(t) = to_toml("scenario", &from_py(d.as_any())?)? else {
            unreachable!("a dict is a table")
        };
        return Ok(Given::Toml(t.to_string()));
    }
    let os = py.import("os")?;
    if let Ok(text) = s.cast::<PyString>() {
        let text: String = text.extract()?;
        let text = text.as_str();
        // TOML text has a key and a value; a path has neither '=' nor a newline.
        if text.contains('=') || text.contains('\n') {
            return Ok(Given::Toml(text.to_owned()));
        }
        return Ok(Given::File(PathBuf::from(text)));
    }
    let path: String = os.call_method1("fspath", (s,))?.extract()?;
    Ok(Given::File(PathBuf::from(path)))
}

impl Given {
    fn source(&self) -> Source<'_> {
        match self {
            Given::Default => Source::Default,
            Given::File(p) => Source::File(p),
            Given::Toml(text) => Source::Toml {
                text,
                base: Path::new("."),
            },
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The registry.

/// Every parameter: `name`, `kind` (`real`, `integer` or `text`), `unit`, `default`, `min`,
/// `max` (numbers only), `choices` (text only), `track`, `vehicle`, `description`.
#[pyfunction]
fn parameters(py: Python<'_>) -> PyResult<Py<PyList>> {
    let base = Scenario::default();
    let out = PyList::empty(py);
    for (i, spec) in Scenario::specs().iter().enumerate() {
        let d = PyDict::new(py);
        d.set_item("name", spec.name)?;
        d.set_item(
            "kind",
            match spec.kind {
                slabtrack::params::ParamKind::Real => "real",
                slabtrack::params::ParamKind::Integer => "integer",
            },
        )?;
        d.set_item("unit", spec.unit)?;
        d.set_item("default", base.get(i))?;
        d.set_item("min", spec.min)?;
        d.set_item("max", spec.max)?;
        d.set_item("track", spec.track)?;
        d.set_item("vehicle", spec.vehicle)?;
        d.set_item("description", spec.description)?;
        out.append(d)?;
    }
    for &(name, choices) in slabtrack::params::TEXT_PARAMETERS {
        let d = PyDict::new(py);
        d.set_item("name", name)?;
        d.set_item("kind", "text")?;
        d.set_item("default", base.get_text(name))?;
        d.set_item("choices", choices)?;
        out.append(d)?;
    }
    Ok(out.unbind())
}

// ---------------------------------------------------------------------------------------------
// solve.

/// A passage: its columns (`time`, `wheel[1].F`, …) as numpy arrays and its summary.
#[pyclass(module = "slabtrack", name = "Result", frozen)]
struct Result_ {
    #[pyo3(get)]
    columns: Py<PyList>,
    series: Py<PyDict>,
    #[pyo3(get)]
    summary: Py<PyDict>,
}

#[pymethods]
impl Result_ {
    /// Column name → numpy array, one value per row (the static start, then every step).
    #[getter]
    fn series(&self, py: Python<'_>) -> Py<PyDict> {
        self.series.clone_ref(py)
    }

    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        match self.series.bind(py).get_item(name)? {
            Some(a) => Ok(a.unbind()),
            None => Err(pyo3::exceptions::PyKeyError::new_err(format!(
                "{name}: no such column (`columns` lists them)"
            ))),
        }
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.columns.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let steps = self.summary.bind(py).get_item("steps")?;
        Ok(format!(
            "<slabtrack.Result: {} columns, {} steps>",
            self.columns.bind(py).len(),
            steps.map_or("?".into(), |s| s.to_string())
        ))
    }
}

/// The rows and summary of one passage, computed without the GIL.
struct Passage {
    columns: Vec<String>,
    data: Vec<f64>,
    summary: serde_json::Map<String, Value>,
}

fn passage(s: &Scenario) -> Result<Passage, String> {
    let mut model = Coupled::new(s).map_err(|e| e.to_string())?;
    let columns = model.columns();
    let mut report = RowSummary::new(
        &columns,
        Limits::from(&s.assessment),
        Some(s.vehicle.static_wheel_load()),
    );
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a whole step count in [1, MAX_STEPS]"
    )]
    let rows = s.passage_steps() as usize + 1;
    let mut data = Vec::with_capacity(rows * columns.len());
    let mut summary = Summary::default();
    let result = model.run_into(
        &mut summary,
        |row| {
            data.extend_from_slice(row);
            report.push(row);
            ControlFlow::Continue(())
        },
        |_| {},
    );
    if let Err(e) = result {
        return Err(format!(
            "{e} (at t = {} s after {} steps)",
            summary.simulated_s, summary.steps
        ));
    }
    // As `slabtrack solve` writes summary.json: the rows' summary, the run's figures over it.
    let mut out = report.json();
    if let Ok(Value::Object(m)) = serde_json::to_value(&summary) {
        out.extend(m);
    }
    Ok(Passage {
        columns,
        data,
        summary: out,
    })
}

/// One passage of the monolithic solver, as `slabtrack solve SCENARIO --set …` runs it.
#[pyfunction]
#[pyo3(signature = (scenario = None, set = None))]
fn solve(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<Result_> {
    let given = given(py, scenario)?;
    let items = set_items(set)?;
    let flags = Flags {
        set: &items,
        set_option: Some("set"),
        ..Default::default()
    };
    let s = case::scenario_from(given.source(), None, &flags).map_err(|e| case_error(py, e))?;
    let p = py.detach(|| passage(&s)).map_err(SolveError::new_err)?;
    let n = p.columns.len();
    let series = PyDict::new(py);
    for (j, name) in p.columns.iter().enumerate() {
        let column: Vec<f64> = p.data.iter().skip(j).step_by(n).copied().collect();
        series.set_item(name, PyArray1::from_vec(py, column))?;
    }
    let summary = to_py(py, &Value::Object(p.summary))?;
    Ok(Result_ {
        columns: PyList::new(py, &p.columns)?.unbind(),
        series: series.unbind(),
        summary: summary.bind(py).cast::<PyDict>()?.clone().unbind(),
    })
}

// ---------------------------------------------------------------------------------------------
// The studies.

/// A study's request as the command line's options: `{"wavelength": "5,10", "speed": 350,
/// "set": ["numerics.dt=2e-4"], "whole_passages": True}` is `--wavelength 5,10 --speed 350
/// --set numerics.dt=2e-4 --whole-passages`; the defaults are the command's. The request is
/// parsed by the command's own parser, so that its defaults and refusals are the same.
fn args<A: Args + FromArgMatches>(study: &'static str, request: &Value) -> Result<A, String> {
    let Value::Object(m) = request else {
        return Err(format!("{study}: the request is a dict of options"));
    };
    let mut argv = vec![study.to_string()];
    let text = |v: &Value| match v {
        Value::String(s) => s.clone(),
        Value::Number(n) => n
            .as_f64()
            .filter(|_| !n.is_i64() && !n.is_u64())
            .map_or(n.to_string(), |f| format!("{f}")),
        other => other.to_string(),
    };
    for (k, v) in m {
        if k == "scenario" {
            match v {
                Value::Null => {}
                Value::String(path) => argv.push(path.clone()),
                _ => return Err(format!("{study}: scenario = {v}: the path of a TOML file")),
            }
            continue;
        }
        let flag = format!("--{}", k.replace('_', "-"));
        match v {
            Value::Null | Value::Bool(false) => {}
            Value::Bool(true) => argv.push(flag),
            // `--flag=value`, so that a value may start with '-'.
            Value::Array(items) if k == "set" => {
                for item in items {
                    argv.push(format!("{flag}={}", text(item)));
                }
            }
            Value::Object(items) if k == "set" => {
                for (name, value) in items {
                    argv.push(format!("{flag}={name}={}", text(value)));
                }
            }
            Value::Array(items) => {
                let list = items.iter().map(text).collect::<Vec<_>>().join(",");
                argv.push(format!("{flag}={list}"));
            }
            v => argv.push(format!("{flag}={}", text(v))),
        }
    }
    let command = A::augment_args(clap::Command::new(study));
    let matches = command
        .try_get_matches_from(&argv)
        .map_err(|e| e.render().to_string().trim().to_string())?;
    A::from_arg_matches(&matches).map_err(|e| e.to_string())
}

fn allowable_plan(request: &Value) -> Result<allowable::Plan, String> {
    let a: AllowableArgs = args("allowable", request)?;
    allowable::plan(&a.request())
}

fn scope_plan(request: &Value) -> Result<(scope::Plan, Option<PathBuf>), String> {
    let a: ScopeArgs = args("scope", request)?;
    Ok((scope::plan(&a.request())?.0, a.scenario.clone()))
}

fn never() -> Option<String> {
    None
}

fn outcome_json(r: &Result<allowable::Outcome, String>) -> Value {
    match r {
        Err(e) => serde_json::json!({ "error": e }),
        Ok(o) => serde_json::json!({
            "values": serde_json::to_value(&o.values).unwrap_or(Value::Null),
            "steps": o.steps,
            "wall_s": o.wall_s,
            "cut_short": o.cut_short,
            "zone_bore": o.zone_bore,
        }),
    }
}

fn outcome_of(plan: &allowable::Plan, v: &Value) -> Result<allowable::Outcome, String> {
    if let Some(e) = v.get("error") {
        return Err(e.as_str().unwrap_or("the case failed").to_string());
    }
    let bad = |what: &str| format!("an allowable case's result: {what}");
    let values: Values = serde_json::from_value(v.get("values").cloned().unwrap_or_default())
        .map_err(|e| bad(&e.to_string()))?;
    let verdict = values.assess(&plan.limits);
    Ok(allowable::Outcome {
        verdict,
        values,
        steps: v
            .get("steps")
            .and_then(Value::as_u64)
            .ok_or_else(|| bad("steps"))? as usize,
        wall_s: v.get("wall_s").and_then(Value::as_f64).unwrap_or(0.0),
        cut_short: v.get("cut_short").and_then(Value::as_bool).unwrap_or(false),
        zone_bore: v.get("zone_bore").and_then(Value::as_bool).unwrap_or(false),
    })
}

fn run_json(r: Option<&Result<PatternRun, String>>) -> Value {
    match r {
        None => Value::Null,
        Some(Err(e)) => serde_json::json!({ "error": e }),
        Some(Ok(p)) => serde_json::to_value(p).unwrap_or(Value::Null),
    }
}

fn run_of(v: Option<&Value>) -> Result<Option<Result<PatternRun, String>>, String> {
    match v {
        None | Some(Value::Null) => Ok(None),
        Some(v) => match v.get("error") {
            Some(e) => Ok(Some(Err(e
                .as_str()
                .unwrap_or("the run failed")
                .to_string()))),
            None => serde_json::from_value(v.clone())
                .map(|p| Some(Ok(p)))
                .map_err(|e| format!("a scope case's result: {e}")),
        },
    }
}

fn kind_json(k: Kind) -> Value {
    Value::from(match k {
        Kind::Grid => "grid",
        Kind::Search(b) => b.as_str(),
    })
}

fn kind_of(v: &Value) -> Result<Kind, String> {
    match v.as_str() {
        Some("grid") => Ok(Kind::Grid),
        Some(s) => Boundary::BOTH
            .into_iter()
            .find(|b| b.as_str() == s)
            .map(Kind::Search)
            .ok_or_else(|| format!("a scope task's kind: {s}")),
        None => Err("a scope task's kind".into()),
    }
}

/// A task as its dict: the study, its request, what to run.
fn allowable_task(request: &Value, t: &allowable::Task) -> Value {
    serde_json::json!({
        "study": "allowable",
        "request": request,
        "series": t.series,
        "depth": t.depth,
        "grid": t.grid,
        "whole": t.whole,
        "twin": t.twin,
    })
}

fn scope_task(request: &Value, t: &scope::Task) -> Value {
    serde_json::json!({
        "study": "scope",
        "request": request,
        "series": t.series,
        "depth": t.depth,
        "kind": kind_json(t.kind),
    })
}

fn field<'v>(case: &'v Value, k: &str) -> Result<&'v Value, String> {
    case.get(k).ok_or_else(|| format!("a case without `{k}`"))
}

fn series_of(case: &Value) -> Result<usize, String> {
    field(case, "series")?
        .as_u64()
        .map(|s| s as usize)
        .ok_or_else(|| "a case's series".to_string())
}

fn depth_of(case: &Value) -> Result<f64, String> {
    field(case, "depth")?
        .as_f64()
        .ok_or_else(|| "a case's depth".to_string())
}

/// Runs one task dict of a plan (a study's case), without the GIL: its result dict.
fn run_task(case: &Value) -> Result<Value, String> {
    let request = field(case, "request")?;
    match field(case, "study")?.as_str() {
        Some("allowable") => {
            let plan = allowable_plan(request)?;
            let t = allowable::Task {
                series: series_of(case)?,
                depth: depth_of(case)?,
                grid: field(case, "grid")?.as_bool().unwrap_or(true),
                whole: field(case, "whole")?.as_bool().unwrap_or(false),
                twin: case.get("twin").and_then(Value::as_u64).map(|s| s as usize),
            };
            if t.series >= plan.series.len() {
                return Err(format!(
                    "series {}: the plan has {}",
                    t.series,
                    plan.series.len()
                ));
            }
            let runner = allowable::Runner {
                plan: &plan,
                stop: &never,
            };
            Ok(outcome_json(&runner.task(&t)))
        }
        Some("scope") => {
            let (plan, file) = scope_plan(request)?;
            let t = scope::Task {
                series: series_of(case)?,
                depth: depth_of(case)?,
                kind: kind_of(field(case, "kind")?)?,
            };
            if t.series >= plan.series.len() {
                return Err(format!(
                    "series {}: the plan has {}",
                    t.series,
                    plan.series.len()
                ));
            }
            let runner = scope::Runner {
                file: file.as_ref(),
                stop: &never,
            };
            let c = runner.task(&plan, &t);
            Ok(serde_json::json!({
                "partial": run_json(Some(&c.partial)),
                "contact": run_json(c.contact.as_ref()),
                "gapped": run_json(c.gapped.as_ref()),
            }))
        }
        other => Err(format!("a case of study {other:?}: allowable or scope")),
    }
}

/// Runs one case of a plan (a dict from `next_batch`) and returns its result (a dict for
/// `feed`). Both are plain values: a cluster may ship them.
#[pyfunction]
fn run_case(py: Python<'_>, case: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    let case = from_py(case)?;
    let result = py.detach(|| run_task(&case)).map_err(StudyError::new_err)?;
    to_py(py, &result)
}

/// The allowable-settlement map as a plan any scheduler drives.
#[pyclass(module = "slabtrack.studies")]
struct AllowablePlan {
    request: Value,
    plan: allowable::Plan,
    study: Option<allowable::Study>,
    map: Option<allowable::Map>,
}

impl AllowablePlan {
    fn study(&mut self) -> PyResult<&mut allowable::Study> {
        self.study
            .as_mut()
            .ok_or_else(|| StudyError::new_err("the map is complete: result() gives it"))
    }

    fn finish(&mut self) {
        if self.map.is_none() && self.study.as_ref().is_some_and(|s| s.pending().is_none()) {
            let study = self.study.take().expect("checked");
            self.map = Some(study.map(&self.plan));
        }
    }

    fn complete(&self) -> PyResult<&allowable::Map> {
        self.map.as_ref().ok_or_else(|| {
            StudyError::new_err("the map has cases pending: next_batch() gives them")
        })
    }
}

#[pymethods]
impl AllowablePlan {
    /// The cases to run next (dicts), or `None` once the map is complete.
    fn next_batch(&mut self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.finish();
        let Some(study) = self.study.as_ref() else {
            return Ok(None);
        };
        let tasks = study.pending().unwrap_or(&[]);
        let v = Value::Array(
            tasks
                .iter()
                .map(|t| allowable_task(&self.request, t))
                .collect(),
        );
        Ok(Some(to_py(py, &v)?))
    }

    /// Takes the results of the cases of `next_batch`, in their order.
    fn feed(&mut self, results: &Bound<'_, PyAny>) -> PyResult<()> {
        let results = from_py(results)?;
        let Value::Array(results) = results else {
            return Err(StudyError::new_err("feed: a list of results"));
        };
        let n = self.study()?.pending().map_or(0, <[_]>::len);
        if results.len() != n {
            return Err(StudyError::new_err(format!(
                "feed: {} results for {n} cases",
                results.len()
            )));
        }
        let outcomes = results.iter().map(|r| outcome_of(&self.plan, r)).collect();
        let plan = &self.plan;
        self.study
            .as_mut()
            .expect("checked above")
            .feed(plan, outcomes);
        self.finish();
        Ok(())
    }

    /// Runs the whole map on this machine's threads (the request's `threads`, else all cores),
    /// without the GIL.
    fn run(&mut self, py: Python<'_>) -> PyResult<()> {
        let pool = Pool::new(self.plan.threads).map_err(StudyError::new_err)?;
        let plan = &self.plan;
        let study = self
            .study
            .as_mut()
            .ok_or_else(|| StudyError::new_err("the map is complete"))?;
        py.detach(|| {
            let runner = allowable::Runner { plan, stop: &never };
            while let Some(tasks) = study.pending() {
                let tasks = tasks.to_vec();
                let outcomes = pool.map(&tasks, &|t| runner.task(t));
                study.feed(plan, outcomes);
            }
        });
        self.finish();
        Ok(())
    }

    /// The map: `entries` (one per series: wavelength_m, speed_kmh, pattern, status, depth_m,
    /// bracket_m, governing, evaluations) and `cases` (series, depth_m, grid, error, pass,
    /// governing, exceeded, values, steps).
    fn result(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let map = self.complete()?;
        let entries: Vec<Value> = map
            .entries
            .iter()
            .map(|e| {
                let s = &map.series[e.series];
                let (lo, hi) = e.bracket();
                serde_json::json!({
                    "wavelength_m": s.wavelength,
                    "speed_kmh": s.speed_run_kmh,
                    "pattern": s.pattern.to_string(),
                    "status": e.status.as_str(),
                    "depth_m": e.depth(),
                    "bracket_m": [lo, hi],
                    "grid_bracket_m": [e.grid_bracket.0, e.grid_bracket.1],
                    "grid_monotone": e.grid_monotone,
                    "passes_again_from_m": e.passes_again_from,
                    "governing": map.governing(e),
                    "evaluations": e.located.map(|l| l.evaluations),
                    "rounds": e.located.map(|l| l.rounds),
                })
            })
            .collect();
        let cases: Vec<Value> = map
            .cases
            .iter()
            .map(|c| {
                let mut v = serde_json::json!({
                    "series": c.series,
                    "depth_m": c.depth,
                    "grid": c.grid,
                });
                match &c.run {
                    Err(e) => v["error"] = Value::from(e.as_str()),
                    Ok(o) => {
                        v["error"] = Value::Null;
                        v["pass"] = Value::from(o.verdict.pass);
                        v["governing"] = o.verdict.governing.map_or(Value::Null, Value::from);
                        v["exceeded"] = Value::from(o.verdict.exceeded());
                        v["values"] = Value::Object(o.values.json());
                        v["steps"] = Value::from(o.steps);
                    }
                }
                v
            })
            .collect();
        to_py(
            py,
            &serde_json::json!({
                "sections_per_round": map.sections,
                "limits": map.limits.json(),
                "entries": entries,
                "cases": cases,
            }),
        )
    }

    /// Writes the map's files as `slabtrack allowable --out DIR` does (allowable.json,
    /// allowable.csv, cases.csv, allowable.png).
    fn write(&self, dir: PathBuf) -> PyResult<()> {
        slabtrack_cli::allowable::write(self.complete()?, &dir)
            .map_err(|e| Error::new_err(e.to_string()))
    }
}

/// The allowable-settlement map of `request` (the options of `slabtrack allowable`) as a plan.
#[pyfunction]
#[pyo3(name = "allowable")]
fn allowable_plan_of(request: &Bound<'_, PyAny>) -> PyResult<AllowablePlan> {
    let request = from_py(request)?;
    let plan = allowable_plan(&request).map_err(StudyError::new_err)?;
    let study = allowable::Study::new(&plan);
    Ok(AllowablePlan {
        request,
        plan,
        study: Some(study),
        map: None,
    })
}

/// The settlement scope map as a plan any scheduler drives.
#[pyclass(module = "slabtrack.studies")]
struct ScopePlan {
    request: Value,
    plan: scope::Plan,
    file: Option<PathBuf>,
    study: Option<scope::Study>,
    sweep: Option<scope::Sweep>,
}

impl ScopePlan {
    fn finish(&mut self) {
        if self.sweep.is_none() && self.study.as_ref().is_some_and(|s| s.pending().is_none()) {
            let study = self.study.take().expect("checked");
            self.sweep = Some(study.sweep(&self.plan));
        }
    }

    fn complete(&self) -> PyResult<&scope::Sweep> {
        self.sweep.as_ref().ok_or_else(|| {
            StudyError::new_err("the sweep has cases pending: next_batch() gives them")
        })
    }
}

#[pymethods]
impl ScopePlan {
    /// The cases to run next (dicts), or `None` once the sweep is complete.
    fn next_batch(&mut self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.finish();
        let Some(study) = self.study.as_ref() else {
            return Ok(None);
        };
        let tasks = study.pending().unwrap_or(&[]);
        let v = Value::Array(tasks.iter().map(|t| scope_task(&self.request, t)).collect());
        Ok(Some(to_py(py, &v)?))
    }

    /// Takes the results of the cases of `next_batch`, in their order.
    fn feed(&mut self, results: &Bound<'_, PyAny>) -> PyResult<()> {
        let Value::Array(results) = from_py(results)? else {
            return Err(StudyError::new_err("feed: a list of results"));
        };
        let study = self
            .study
            .as_mut()
            .ok_or_else(|| StudyError::new_err("the sweep is complete: result() gives it"))?;
        let tasks = study.pending().unwrap_or(&[]).to_vec();
        if results.len() != tasks.len() {
            return Err(StudyError::new_err(format!(
                "feed: {} results for {} cases",
                results.len(),
                tasks.len()
            )));
        }
        let mut cases = Vec::with_capacity(tasks.len());
        for (t, r) in tasks.iter().zip(&results) {
            let partial = run_of(r.get("partial"))
                .and_then(|p| p.ok_or_else(|| "a scope case without its partial run".into()))
                .map_err(StudyError::new_err)?;
            cases.push(scope::Case {
                series: t.series,
                depth: t.depth,
                kind: t.kind,
                partial,
                contact: run_of(r.get("contact")).map_err(StudyError::new_err)?,
                gapped: run_of(r.get("gapped")).map_err(StudyError::new_err)?,
            });
        }
        study.feed(&self.plan, cases);
        self.finish();
        Ok(())
    }

    /// Runs the whole sweep on this machine's threads (the request's `threads`, else all
    /// cores), without the GIL.
    fn run(&mut self, py: Python<'_>) -> PyResult<()> {
        let pool = Pool::new(self.plan.threads).map_err(StudyError::new_err)?;
        let plan = &self.plan;
        let file = self.file.as_ref();
        let study = self
            .study
            .as_mut()
            .ok_or_else(|| StudyError::new_err("the sweep is complete"))?;
        py.detach(|| {
            let runner = scope::Runner { file, stop: &never };
            while let Some(tasks) = study.pending() {
                let tasks = tasks.to_vec();
                let cases = pool.map(&tasks, &|t| runner.task(plan, t));
                study.feed(plan, cases);
            }
        });
        self.finish();
        Ok(())
    }

    /// The sweep: `boundaries` (one per series and boundary: wavelength_m, speed_kmh,
    /// boundary, status, depth_m, bracket_m) and `cases` (series, depth_m, kind, scope, and
    /// each pattern's run).
    fn result(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let sweep = self.complete()?;
        let boundaries: Vec<Value> = sweep
            .boundaries
            .iter()
            .map(|b| {
                let s = &sweep.series[b.series];
                let located = b.located.as_ref();
                serde_json::json!({
                    "variant": s.variant,
                    "wavelength_m": s.wavelength,
                    "speed_kmh": s.speed_run_kmh,
                    "boundary": b.boundary.as_str(),
                    "depth_m": b.depth(),
                    "bracket_m": located.map(|l| [l.lo, l.hi]),
                    "grid_monotone": b.grid_monotone,
                    "rounds": located.map(|l| l.rounds),
                })
            })
            .collect();
        let cases: Vec<Value> = sweep
            .cases
            .iter()
            .map(|c| {
                serde_json::json!({
                    "series": c.series,
                    "depth_m": c.depth,
                    "kind": kind_json(c.kind),
                    "scope": c.scope().map(|s| s.as_str()),
                    "partial": run_json(Some(&c.partial)),
                    "contact": run_json(c.contact.as_ref()),
                    "gapped": run_json(c.gapped.as_ref()),
                })
            })
            .collect();
        to_py(
            py,
            &serde_json::json!({
                "sections_per_round": sweep.sections,
                "boundaries": boundaries,
                "cases": cases,
            }),
        )
    }

    /// Writes the sweep's files as `slabtrack scope --out DIR` does (cases.csv,
    /// boundaries.json, scope_map.png; with `sensitivity` also sensitivity.csv and .png).
    fn write(&self, dir: PathBuf) -> PyResult<()> {
        slabtrack_cli::scope::output::write(self.complete()?, &dir, self.plan.sensitivity)
            .map_err(|e| Error::new_err(e.to_string()))
    }
}

/// The settlement scope map of `request` (the options of `slabtrack scope`) as a plan.
#[pyfunction]
#[pyo3(name = "scope")]
fn scope_plan_of(request: &Bound<'_, PyAny>) -> PyResult<ScopePlan> {
    let request = from_py(request)?;
    let (plan, file) = scope_plan(&request).map_err(StudyError::new_err)?;
    let study = scope::Study::new(&plan);
    Ok(ScopePlan {
        request,
        plan,
        file,
        study: Some(study),
        sweep: None,
    })
}

/// The folder this module was built in: `target/fmu/` beside it holds the FMUs that
/// `slabtrack fmu build` packaged there.
const BUILD_ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

#[pymodule]
fn _slabtrack(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("SolveError", py.get_type::<SolveError>())?;
    m.add("StudyError", py.get_type::<StudyError>())?;
    m.add("BUILD_ROOT", BUILD_ROOT)?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Result_>()?;
    m.add_class::<AllowablePlan>()?;
    m.add_class::<ScopePlan>()?;
    m.add_function(wrap_pyfunction!(parameters, m)?)?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(run_case, m)?)?;
    m.add_function(wrap_pyfunction!(allowable_plan_of, m)?)?;
    m.add_function(wrap_pyfunction!(scope_plan_of, m)?)?;
    Ok(())
}
