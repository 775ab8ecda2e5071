//! `aerofdi._native`: the Rust side of the Python package (`python/aerofdi`). It converts
//! Python values to the library's and back; every computation is the library's own (`fit`,
//! `evaluate`, the core's monitor, `inject_csv`, the simulator), run with the GIL released.
//! DataFrames reach it as `(name, column names, float64 arrays)`, built by the Python layer.

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use aerofdi::evaluate::{Evaluation, Settings};
use aerofdi::identify::{Fitting, FlightSummary, Role, Step};
use aerofdi::owned_monitor::{MonitorEvent, OwnedMonitor};
use aerofdi::{Config, Error, Flight, Method, ModelFile};
use aerofdi_core::Frame;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    aerofdi,
    ConfigError,
    PyValueError,
    "A configuration with a wrong, missing or unknown key."
);
pyo3::create_exception!(
    aerofdi,
    DataError,
    PyValueError,
    "A flight that cannot be read: a missing column, a bad value, a time that does not increase."
);
pyo3::create_exception!(
    aerofdi,
    ModelError,
    PyValueError,
    "A model file that is malformed, of another format or version, or inconsistent."
);
pyo3::create_exception!(
    aerofdi,
    IdentifyError,
    PyValueError,
    "Flights that do not allow identification (too few samples, a constant column)."
);
pyo3::create_exception!(
    aerofdi,
    EvaluateError,
    PyValueError,
    "A campaign that cannot be run as asked (unknown sensor, no max_fault, bad setting)."
);
pyo3::create_exception!(
    aerofdi,
    OutputError,
    PyOSError,
    "A file that cannot be read or written, or an output path that is an input."
);

/// The library's error as the Python exception of its kind, with the library's message.
fn py_err(e: Error) -> PyErr {
    let message = e.to_string();
    match e {
        Error::Config { .. } => ConfigError::new_err(message),
        Error::Data { .. } => DataError::new_err(message),
        Error::Model { .. } | Error::Core { .. } => ModelError::new_err(message),
        Error::Identify { .. } => IdentifyError::new_err(message),
        Error::Evaluate { .. } => EvaluateError::new_err(message),
        Error::Io { .. } | Error::Output { .. } | Error::Figure { .. } => {
            OutputError::new_err(message)
        }
    }
}

fn parse_method(text: &str) -> PyResult<Method> {
    text.parse::<Method>().map_err(|_| {
        PyValueError::new_err(format!(
            "`{text}` is not a method: use maha-pr, maha-tr, rbe-pr or rbe-tr"
        ))
    })
}

/// A flight as Python gives it: a file, or a frame's columns.
enum FlightArg {
    Path(PathBuf),
    Columns {
        name: PathBuf,
        columns: Vec<(String, Vec<f64>)>,
    },
}

impl<'a, 'py> FromPyObject<'a, 'py> for FlightArg {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok((name, names, arrays)) =
            obj.extract::<(String, Vec<String>, Vec<PyReadonlyArray1<'py, f64>>)>()
        {
            let columns = names
                .into_iter()
                .zip(arrays)
                .map(|(n, a)| (n, a.as_array().to_vec()))
                .collect();
            return Ok(FlightArg::Columns {
                name: PathBuf::from(name),
                columns,
            });
        }
        Ok(FlightArg::Path(obj.extract::<PathBuf>()?))
    }
}

impl FlightArg {
    fn read(&self, config: &Config) -> aerofdi::Result<Flight> {
        match self {
            FlightArg::Path(path) => aerofdi::data::read_flight(path, config),
            FlightArg::Columns { name, columns } => {
                aerofdi::data::columns::flight_from_columns(name, config, columns)
            }
        }
    }

    fn path(&self) -> Option<&Path> {
        match self {
            FlightArg::Path(p) => Some(p),
            FlightArg::Columns { .. } => None,
        }
    }
}

/// Reads flights, refusing a file given twice as the CLI does.
fn read_flights(flights: &[FlightArg], config: &Config) -> aerofdi::Result<Vec<Flight>> {
    let paths: Vec<&Path> = flights.iter().filter_map(FlightArg::path).collect();
    aerofdi::data::refuse_repeated_flights(&paths)?;
    flights.iter().map(|f| f.read(config)).collect()
}

/// Times of the used samples and their residuals, samples × sensors.
type Residuals<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// A fitted model (`aerofdi.Model` wraps it).
#[pyclass(module = "aerofdi._native", name = "Model", frozen)]
struct PyModel {
    model: Arc<ModelFile>,
    /// Where it was read from, for messages (`<model in memory>` when fitted here).
    path: PathBuf,
}

impl PyModel {
    fn new(model: ModelFile, path: PathBuf) -> PyModel {
        PyModel {
            model: Arc::new(model),
            path,
        }
    }
}

#[pymethods]
impl PyModel {
    /// Reads a model file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyModel> {
        let model = py.detach(|| ModelFile::read(&path)).map_err(py_err)?;
        Ok(PyModel::new(model, path))
    }

    /// A model from the text of a model file; `name` stands for its path in messages.
    #[staticmethod]
    fn from_json(text: &str, name: PathBuf) -> PyResult<PyModel> {
        let model = ModelFile::from_json(text, &name).map_err(py_err)?;
        Ok(PyModel::new(model, name))
    }

    /// Writes the model file: the same bytes as `aerofdi fit --out`.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.model.write(&path)).map_err(py_err)
    }

    /// The model file's text.
    fn to_json(&self) -> PyResult<String> {
        self.model.to_json().map_err(py_err)
    }

    #[getter]
    fn sensors(&self) -> Vec<String> {
        self.model.sensors.iter().map(|s| s.name.clone()).collect()
    }

    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.model.inputs.iter().map(|s| s.name.clone()).collect()
    }

    /// The columns the model's configuration reads from a table: time, then every source.
    #[getter]
    fn columns(&self) -> Vec<String> {
        read_columns(&self.model.config)
    }

    /// Primary residuals of the used samples (normalised units, eq 3), rows × sensors, and
    /// the samples' times.
    fn residuals<'py>(&self, py: Python<'py>, flight: FlightArg) -> PyResult<Residuals<'py>> {
        let n = self.model.n_x();
        let (time, residuals) = py
            .detach(|| -> aerofdi::Result<_> {
                let flight = flight.read(&self.model.config)?;
                let mut time = Vec::with_capacity(flight.used_rows());
                let mut out = Vec::with_capacity(flight.used_rows() * n);
                self.each_frame(&flight, |k, frame, _| {
                    time.push(flight.time[k]);
                    out.extend_from_slice(frame.residual());
                    Ok(())
                })?;
                Ok((time, out))
            })
            .map_err(py_err)?;
        let rows = time.len();
        let residuals = residuals.into_pyarray(py).reshape([rows, n])?;
        Ok((time.into_pyarray(py), residuals))
    }

    /// Isolation of every used sample by `method`: times, the isolated sensor's index (−1 when
    /// no direction is defined) and the amplitude estimate in its unit (NaN then).
    #[allow(clippy::type_complexity)]
    fn isolate<'py>(
        &self,
        py: Python<'py>,
        flight: FlightArg,
        method: &str,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let method = parse_method(method)?;
        let (time, sensor, amplitude) = py
            .detach(|| -> aerofdi::Result<_> {
                let flight = flight.read(&self.model.config)?;
                let rows = flight.used_rows();
                let (mut time, mut sensor, mut amplitude) = (
                    Vec::with_capacity(rows),
                    Vec::with_capacity(rows),
                    Vec::with_capacity(rows),
                );
                self.each_frame(&flight, |k, frame, core| {
                    let isolation = core
                        .isolation(method, frame)
                        .map_err(aerofdi::bridge::core_error)?;
                    time.push(flight.time[k]);
                    sensor.push(isolation.map_or(-1, |i| i.sensor as i64));
                    amplitude.push(isolation.map_or(f64::NAN, |i| i.amplitude));
                    Ok(())
                })?;
                Ok((time, sensor, amplitude))
            })
            .map_err(py_err)?;
        Ok((
            time.into_pyarray(py),
            sensor.into_pyarray(py),
            amplitude.into_pyarray(py),
        ))
    }

    /// The online monitor of this model with `method`; with `trigger_at` the bank starts at
    /// that time instead of at the detector's first alarm.
    #[pyo3(signature = (method = "rbe-tr", trigger_at = None))]
    fn monitor(&self, method: &str, trigger_at: Option<f64>) -> PyResult<PyMonitor> {
        let method = parse_method(method)?;
        let inner =
            OwnedMonitor::new(&self.model, &self.path, method, trigger_at).map_err(py_err)?;
        Ok(PyMonitor {
            inner,
            model: self.model.clone(),
        })
    }
}

impl PyModel {
    /// Calls `each(row, frame, core)` for the used rows of `flight` whose values are finite.
    fn each_frame(
        &self,
        flight: &Flight,
        each: impl FnMut(usize, &Frame<'_>, &aerofdi_core::PreparedModel<'_>) -> aerofdi::Result<()>,
    ) -> aerofdi::Result<()> {
        aerofdi::bridge::ModelBuffers::new(&self.model).each_frame(flight, each)
    }
}

/// An event as a tuple: `(time, kind, sensor name or None, amplitude or None, detected_at or
/// None)`.
type EventTuple = (f64, &'static str, Option<String>, Option<f64>, Option<f64>);

fn event_tuple(e: &MonitorEvent, model: &ModelFile) -> EventTuple {
    (
        e.time,
        e.kind.as_str(),
        e.sensor.map(|s| model.sensors[s].name.clone()),
        e.amplitude,
        e.detected_at,
    )
}

/// The online monitor (`aerofdi.Monitor` wraps it).
#[pyclass(module = "aerofdi._native", name = "Monitor")]
struct PyMonitor {
    inner: OwnedMonitor,
    model: Arc<ModelFile>,
}

#[pymethods]
impl PyMonitor {
    /// One sample: time, sensor values and inputs in model order and units. Returns its
    /// events.
    fn step(&mut self, time: f64, x: Vec<f64>, u: Vec<f64>) -> PyResult<Vec<EventTuple>> {
        let events = self.inner.step(time, &x, &u).map_err(py_err)?;
        Ok(events.iter().map(|e| event_tuple(e, &self.model)).collect())
    }

    /// Every row of a flight (read with the model's configuration); its events.
    fn run(&mut self, py: Python<'_>, flight: FlightArg) -> PyResult<Vec<EventTuple>> {
        let model = self.model.clone();
        let inner = &mut self.inner;
        let events = py
            .detach(|| {
                let flight = flight.read(&model.config)?;
                inner.run(&flight)
            })
            .map_err(py_err)?;
        Ok(events.iter().map(|e| event_tuple(e, &model)).collect())
    }

    #[getter]
    fn method(&self) -> &'static str {
        self.inner.method().as_str()
    }
}

/// Identification: the same model as `aerofdi fit`. `config` is a TOML file, or with
/// `config_json` the configuration's keys as JSON text.
#[pyfunction]
#[pyo3(signature = (config, train, validate, config_json = false))]
fn fit(
    py: Python<'_>,
    config: &str,
    train: Vec<FlightArg>,
    validate: Vec<FlightArg>,
    config_json: bool,
) -> PyResult<PyModel> {
    let model = py
        .detach(|| -> aerofdi::Result<ModelFile> {
            let config = read_config(config, config_json)?;
            let all: Vec<&Path> = train
                .iter()
                .chain(&validate)
                .filter_map(FlightArg::path)
                .collect();
            aerofdi::data::refuse_repeated_flights(&all)?;
            let train = train
                .iter()
                .map(|f| f.read(&config))
                .collect::<aerofdi::Result<Vec<_>>>()?;
            let validate = validate
                .iter()
                .map(|f| f.read(&config))
                .collect::<aerofdi::Result<Vec<_>>>()?;
            aerofdi::fit(&config, &train, &validate)
        })
        .map_err(py_err)?;
    Ok(PyModel::new(model, PathBuf::from("<model in memory>")))
}

/// A fit in steps (`aerofdi.fleet.fit`): the state between two steps of
/// `aerofdi::identify::stages`, sent to the processes that summarise the flights (pickled as
/// its JSON text). Every summary is JSON text.
#[pyclass(module = "aerofdi._native", name = "Fitting", frozen)]
struct PyFitting {
    fitting: Fitting,
}

#[pymethods]
impl PyFitting {
    /// A fit of `config` (a TOML file, or with `config_json` the keys as JSON text) before its
    /// first step.
    #[new]
    #[pyo3(signature = (config, config_json = false))]
    fn new(config: &str, config_json: bool) -> PyResult<PyFitting> {
        let config = read_config(config, config_json).map_err(py_err)?;
        Ok(PyFitting {
            fitting: aerofdi::FitParams::new(config)
                .check()
                .map_err(py_err)?
                .fitting(),
        })
    }

    /// The state from `to_json`'s text.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<PyFitting> {
        let fitting = py.detach(|| Fitting::from_json(text)).map_err(py_err)?;
        Ok(PyFitting { fitting })
    }

    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        py.detach(|| self.fitting.to_json()).map_err(py_err)
    }

    fn __reduce__(&self, py: Python<'_>) -> PyResult<(Py<PyAny>, (String,))> {
        let from_json = py.get_type::<PyFitting>().getattr("from_json")?.unbind();
        Ok((from_json, (self.to_json(py)?,)))
    }

    /// The next step's name (`extent`, `moments`, `gram`, `residuals`, `fault-free`,
    /// `false-alarms`), None when the model is complete.
    #[getter]
    fn step(&self) -> Option<&'static str> {
        self.fitting.step().map(Step::as_str)
    }

    /// Whether the next step reads the validation flights too.
    #[getter]
    fn reads_validation(&self) -> bool {
        self.fitting.step().is_some_and(Step::reads_validation)
    }

    /// The columns the configuration reads from a table.
    #[getter]
    fn columns(&self) -> Vec<String> {
        read_columns(self.fitting.config())
    }

    /// The next step's summary of one flight of `role` (`train` or `validate`), as JSON text.
    fn map(&self, py: Python<'_>, flight: FlightArg, role: &str) -> PyResult<String> {
        let role = match role {
            "train" => Role::Train,
            "validate" => Role::Validate,
            other => {
                return Err(PyValueError::new_err(format!(
                    "`{other}` is not a role: use train or validate"
                )));
            }
        };
        py.detach(|| {
            let flight = flight.read(self.fitting.config())?;
            self.fitting.map(&flight, role)?.to_json()
        })
        .map_err(py_err)
    }

    /// The state after the next step, from the summaries of every training flight and (when
    /// `reads_validation`) every validation flight, each in flight order.
    fn reduce(
        &self,
        py: Python<'_>,
        train: Vec<String>,
        validate: Vec<String>,
    ) -> PyResult<PyFitting> {
        let fitting = py
            .detach(|| {
                let parse = |texts: &[String]| -> aerofdi::Result<Vec<FlightSummary>> {
                    texts.iter().map(|t| FlightSummary::from_json(t)).collect()
                };
                let (train, validate) = (parse(&train)?, parse(&validate)?);
                self.fitting.clone().reduce(&train, &validate)
            })
            .map_err(py_err)?;
        Ok(PyFitting { fitting })
    }

    /// The model, once every step is reduced.
    fn model(&self) -> PyResult<PyModel> {
        let model = self.fitting.clone().into_model().map_err(py_err)?;
        Ok(PyModel::new(model, PathBuf::from("<model in memory>")))
    }
}

/// The columns `config` reads from a table: the time column, then every signal's source.
fn read_columns(config: &Config) -> Vec<String> {
    let plan = aerofdi::data::Plan::of(config);
    std::iter::once(plan.time_column.clone())
        .chain(plan.wanted.iter().map(|w| w.source_name().to_string()))
        .collect()
}

/// [`read_columns`] of a TOML file, or with `config_json` of the configuration's JSON text.
#[pyfunction]
#[pyo3(signature = (config, config_json = false))]
fn config_columns(config: &str, config_json: bool) -> PyResult<Vec<String>> {
    let config = read_config(config, config_json).map_err(py_err)?;
    Ok(read_columns(&config))
}

fn read_config(config: &str, config_json: bool) -> aerofdi::Result<Config> {
    if config_json {
        config_from_json(config)
    } else {
        Config::read(Path::new(config))
    }
}

/// A configuration from the JSON text of a dict with the keys of the TOML file, checked as the
/// file is.
fn config_from_json(text: &str) -> aerofdi::Result<Config> {
    Config::from_json(text, Path::new("<config dict>"))
}

/// Campaign results (`aerofdi.Evaluation` wraps it).
#[pyclass(module = "aerofdi._native", name = "Evaluation", frozen)]
struct PyEvaluation {
    evaluation: Evaluation,
    model: Arc<ModelFile>,
}

#[pymethods]
impl PyEvaluation {
    /// The text of one of the CSV files `aerofdi evaluate` writes (`offline`, `online`,
    /// `endtoend`, `false_alarms`, `min_amplitude`, `table1`, `traces`), None when the campaign
    /// was not run.
    fn csv(&self, table: &str) -> PyResult<Option<String>> {
        let ev = &self.evaluation;
        Ok(match table {
            "offline" => Some(ev.offline_csv()),
            "online" => ev.online_csv(),
            "endtoend" => ev.endtoend_csv(),
            "false_alarms" => ev.false_alarms_csv(),
            "min_amplitude" => Some(ev.min_amplitude_csv(80.0)),
            "table1" => Some(ev.table1_csv()),
            "traces" => ev.online.is_some().then(|| ev.traces_csv()),
            other => {
                return Err(PyValueError::new_err(format!(
                    "`{other}` is not a table: use offline, online, endtoend, false_alarms, \
                     min_amplitude, table1 or traces"
                )));
            }
        })
    }

    /// Writes the CSV files, the figures and `report.html` into `out_dir`, replaced whole, as
    /// `aerofdi evaluate --out` does; returns the files' paths.
    fn write(&self, py: Python<'_>, out_dir: PathBuf) -> PyResult<Vec<PathBuf>> {
        py.detach(|| -> aerofdi::Result<Vec<PathBuf>> {
            let staged = aerofdi::output::StagedDir::new(&out_dir)?;
            let files =
                aerofdi::report::html::write_report(&self.evaluation, &self.model, staged.path())
                    .map_err(|e| staged.relocate(e))?;
            let files = files.iter().map(|f| staged.final_path(f)).collect();
            staged.commit()?;
            Ok(files)
        })
        .map_err(py_err)
    }

    /// The evaluation as JSON text, for [`merge_evaluations`] in another process.
    fn state(&self) -> PyResult<String> {
        aerofdi::fleet::to_json(&self.evaluation).map_err(py_err)
    }

    /// The evaluation flights: `(path, rows, used rows, onset times)`.
    fn flights(&self) -> Vec<(PathBuf, usize, usize, Vec<f64>)> {
        self.evaluation
            .flights
            .iter()
            .map(|f| (f.path.clone(), f.rows, f.used_rows, f.onset_times.clone()))
            .collect()
    }
}

/// The campaigns of `aerofdi evaluate` on `flights`.
#[pyfunction]
#[pyo3(signature = (model, flights, sensors, max_fault, amplitudes, onsets, window_s, online, trace_method, measure_time))]
#[allow(clippy::too_many_arguments)]
fn evaluate(
    py: Python<'_>,
    model: &PyModel,
    flights: Vec<FlightArg>,
    sensors: Vec<String>,
    max_fault: Vec<(String, f64)>,
    amplitudes: usize,
    onsets: usize,
    window_s: f64,
    online: bool,
    trace_method: &str,
    measure_time: bool,
) -> PyResult<PyEvaluation> {
    let settings = Settings {
        sensors,
        max_fault,
        amplitudes,
        onsets,
        window_s,
        online,
        trace_method: parse_method(trace_method)?,
        measure_time,
    };
    let model = model.model.clone();
    let evaluation = py
        .detach(|| {
            let flights = read_flights(&flights, &model.config)?;
            aerofdi::evaluate::evaluate(&model, &flights, &settings, &|_| {})
        })
        .map_err(py_err)?;
    Ok(PyEvaluation { evaluation, model })
}

/// The evaluation of all the flights of `states` (from [`PyEvaluation::state`], one model and
/// settings) with `model`, their counts added.
#[pyfunction]
fn merge_evaluations(
    py: Python<'_>,
    model: &PyModel,
    states: Vec<String>,
) -> PyResult<PyEvaluation> {
    let evaluation = py
        .detach(|| {
            let parts = states
                .iter()
                .map(|s| aerofdi::fleet::from_json(s))
                .collect::<aerofdi::Result<Vec<_>>>()?;
            aerofdi::fleet::merge(parts)
        })
        .map_err(py_err)?;
    Ok(PyEvaluation {
        evaluation,
        model: model.model.clone(),
    })
}

/// `aerofdi inject` on CSV text: the faulty copy's text and `(faulty rows, first faulty time)`.
#[pyfunction]
#[pyo3(signature = (csv, name, time_column, sensor, at, until, shape, amplitude, ramp_s, period_s, duty, seed))]
#[allow(clippy::too_many_arguments)]
fn inject_csv(
    py: Python<'_>,
    csv: Vec<u8>,
    name: PathBuf,
    time_column: &str,
    sensor: String,
    at: f64,
    until: Option<f64>,
    shape: &str,
    amplitude: Option<f64>,
    ramp_s: f64,
    period_s: f64,
    duty: f64,
    seed: u64,
) -> PyResult<(String, usize, f64)> {
    use aerofdi::inject::{FaultSpec, Shape};
    let required = || {
        amplitude.ok_or_else(|| {
            PyValueError::new_err(format!("an amplitude is required for a {shape} fault"))
        })
    };
    let shape = match shape {
        "step" => Shape::Step {
            amplitude: required()?,
        },
        "ramp" => Shape::Ramp {
            amplitude: required()?,
            ramp_s,
        },
        "stuck" if amplitude.is_some() => {
            return Err(PyValueError::new_err(
                "an amplitude does not apply to a stuck sensor (it holds its last value)",
            ));
        }
        "stuck" => Shape::Stuck,
        "noise" => Shape::Noise {
            std: required()?,
            seed,
        },
        "intermittent" => Shape::Intermittent {
            amplitude: required()?,
            period_s,
            duty,
        },
        other => {
            return Err(PyValueError::new_err(format!(
                "`{other}` is not a fault shape: use step, ramp, stuck, noise or intermittent"
            )));
        }
    };
    let fault = FaultSpec {
        sensor,
        at,
        until,
        shape,
    };
    let (out, injected) = py
        .detach(|| {
            let mut out = Vec::with_capacity(csv.len());
            let injected = aerofdi::inject::inject_csv(
                Cursor::new(&csv),
                &mut out,
                &name,
                time_column,
                &fault,
            )?;
            Ok((out, injected))
        })
        .map_err(py_err)?;
    let text = String::from_utf8(out)
        .map_err(|e| DataError::new_err(format!("{}: {e}", name.display())))?;
    Ok((text, injected.faulty_rows, injected.first_time))
}

/// A simulated flight: `(path, role, samples, duration_s)`.
type SimulatedFile = (PathBuf, &'static str, usize, f64);

/// `aerofdi simulate`: writes the data set into `out_dir` (replaced whole); returns the flights
/// as `(path, role, samples, duration_s)` and the configuration's path.
#[pyfunction]
#[pyo3(signature = (out_dir, seed, flights, train, duration_scale))]
fn simulate(
    py: Python<'_>,
    out_dir: PathBuf,
    seed: u64,
    flights: usize,
    train: usize,
    duration_scale: f64,
) -> PyResult<(Vec<SimulatedFile>, PathBuf)> {
    let options = aerofdi_sim::DatasetOptions {
        seed,
        flights,
        train,
        duration_scale,
    };
    py.detach(|| -> PyResult<_> {
        let staged = aerofdi::output::StagedDir::new(&out_dir).map_err(py_err)?;
        let summary = aerofdi_sim::write_dataset(staged.path(), &options).map_err(|e| match e {
            aerofdi_sim::SimError::InvalidArgument(_) => PyValueError::new_err(e.to_string()),
            other => OutputError::new_err(other.to_string()),
        })?;
        let files = summary
            .files
            .iter()
            .map(|f| {
                (
                    staged.final_path(&f.path),
                    f.role.as_str(),
                    f.samples,
                    f.duration_s,
                )
            })
            .collect();
        let config = staged.final_path(&summary.config);
        staged.commit().map_err(py_err)?;
        Ok((files, config))
    })
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyModel>()?;
    m.add_class::<PyMonitor>()?;
    m.add_class::<PyEvaluation>()?;
    m.add_class::<PyFitting>()?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(config_columns, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(merge_evaluations, m)?)?;
    m.add_function(wrap_pyfunction!(inject_csv, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("DataError", py.get_type::<DataError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("IdentifyError", py.get_type::<IdentifyError>())?;
    m.add("EvaluateError", py.get_type::<EvaluateError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
