//! A model as C source for flight software: `aerofdi export --model M.json --c DIR` writes
//! `aerofdi_model.h` and `aerofdi_model.c`, holding the model as `static const` data in the
//! layout of `AerofdiModel` (crates/aerofdi-ffi/include/aerofdi.h), which the C ABI's
//! `aerofdi_monitor_init` reads in place, and how a flight's columns become the model's signals
//! (`AerofdiReading`: the time column, each signal's column, scale and offset, and the sample
//! rule), so that a C program reads a flight as `aerofdi monitor` does.
//!
//! Numbers are written in Rust's shortest round-trip form, which a C compiler reads back to the
//! same `double`; `+∞` (a direction that never alarms) is `INFINITY`. The model's hash is the
//! XXH64 of its JSON that the reports print, so a flight computer can say which model it runs.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use aerofdi_core::{Activation, Method, Statistic};

use crate::bridge::{ModelBuffers, core_error_in};
use crate::config::Comparison;
use crate::data::Plan;
use crate::error::{Error, ModelErrorKind, OutputErrorKind, Result};
use crate::model::ModelFile;

/// The header `export` writes.
pub const HEADER_FILE: &str = "aerofdi_model.h";
/// The source file `export` writes.
pub const SOURCE_FILE: &str = "aerofdi_model.c";
/// Version of the `AerofdiModel` layout written (`AEROFDI_ABI_VERSION` of aerofdi-ffi).
pub const ABI_VERSION: u32 = 1;

/// The two files of a model in C.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CSource {
    /// `aerofdi_model.h`.
    pub header: String,
    /// `aerofdi_model.c`.
    pub source: String,
}

/// XXH64 (seed 0) of the model's JSON: the hash the reports print in hex.
pub fn model_hash(model: &ModelFile) -> Result<u64> {
    Ok(twox_hash::XxHash64::oneshot(0, model.to_json()?.as_bytes()))
}

/// The C source of `model` (read from `model_path`, named in errors). The model is checked with
/// the core first, so that `aerofdi_monitor_init` accepts what is written.
pub fn c_source(model: &ModelFile, model_path: &Path) -> Result<CSource> {
    let buffers = ModelBuffers::new(model);
    buffers
        .check_with_core()
        .map_err(core_error_in(model_path))?;
    let hash = model_hash(model)?;
    let view = buffers.view();
    let calibration = buffers.calibration();
    // The settings that do not depend on the method (the C caller chooses it).
    let config = buffers.monitor_config(Method::RbeTr, Activation::Detector);
    let (n, m) = (view.n, view.m);
    let doubles =
        |name: &str, values: &[f64]| -> Result<String> { c_doubles(name, values, model_path) };

    let mut c = String::new();
    let _ = writeln!(
        c,
        "/* The aerofdi model `{}` (XXH64 {hash:016x}) as C data, written by `aerofdi export`.\n \
         * Do not edit: export the model again. */\n#include <math.h>\n#include <stddef.h>\n\n\
         #include \"{HEADER_FILE}\"\n",
        comment_safe(&model.name)
    );
    let mut total_doubles = 0;
    for (name, values) in [
        ("mean_x", view.mean_x),
        ("std_x", view.std_x),
        ("mean_u", view.mean_u),
        ("std_u", view.std_u),
        ("w", view.w),
        ("wu", view.wu),
        ("s_r", view.s_r),
        ("w_t", view.w_t),
        ("mean_distance_maha_pr", calibration.mean_distance_maha_pr),
        ("mean_distance_maha_tr", calibration.mean_distance_maha_tr),
        ("direction_thresholds", calibration.direction_thresholds),
        (
            "slow_direction_thresholds",
            calibration.slow_direction_thresholds,
        ),
    ] {
        c.push_str(&doubles(name, values)?);
        total_doubles += values.len();
    }
    let sensor_names: Vec<&str> = model.sensors.iter().map(|s| s.name.as_str()).collect();
    let sensor_units: Vec<&str> = model.sensors.iter().map(|s| s.unit.as_str()).collect();
    let input_names: Vec<&str> = model.inputs.iter().map(|s| s.name.as_str()).collect();
    let input_units: Vec<&str> = model.inputs.iter().map(|s| s.unit.as_str()).collect();
    for (name, strings) in [
        ("sensor_names", &sensor_names),
        ("sensor_units", &sensor_units),
        ("input_names", &input_names),
        ("input_units", &input_units),
    ] {
        c.push_str(&c_strings(name, strings));
    }
    let statistic = match config.statistic {
        Statistic::Directional => "AEROFDI_STATISTIC_DIRECTIONAL",
        Statistic::Norm => "AEROFDI_STATISTIC_NORM",
    };
    let number = |what: &str, v: f64| c_double(v).ok_or_else(|| not_finite(model_path, what, v));
    let array = |name: &str, len: usize| {
        if len == 0 {
            "NULL".to_string()
        } else {
            name.to_string()
        }
    };
    let _ = writeln!(c, "const AerofdiModel aerofdi_model = {{");
    let _ = writeln!(
        c,
        "    .abi_version = {ABI_VERSION},\n    .n = {n},\n    .m = {m},"
    );
    for (field, len) in [
        ("mean_x", n),
        ("std_x", n),
        ("mean_u", m),
        ("std_u", m),
        ("w", n * n),
        ("wu", n * m),
        ("s_r", n * n),
        ("w_t", n * n),
        ("mean_distance_maha_pr", n),
        ("mean_distance_maha_tr", n),
        ("direction_thresholds", n),
        ("slow_direction_thresholds", n),
    ] {
        let _ = writeln!(c, "    .{field} = {},", array(field, len));
    }
    let _ = writeln!(
        c,
        "    .threshold = {},\n    .persistence = {},\n    .window = {},\n    .alpha = {},\n    \
         .belief_threshold = {},\n    .statistic = {statistic},\n    .average = {},\n    \
         .slow_average = {},\n    .bias = {},\n    .release = {},\n    .clear = {},\n    \
         .segment_gap_s = {},\n    .sample_time = {},\n    .hash = UINT64_C(0x{hash:016x}),\n    \
         .name = {},",
        number("detection.threshold", config.detector.threshold)?,
        config.detector.persistence,
        config.detector.window,
        number("bayes.alpha_distance", config.alpha)?,
        number("bayes.threshold", config.belief_threshold)?,
        number("the average weight", config.average)?,
        number("the slow average weight", config.slow_average)?,
        number("the bias weight", config.bias)?,
        config.release,
        config.clear,
        number("data.segment_gap_s", model.config.data.segment_gap_s)?,
        number("sample_time", model.sample_time)?,
        c_string(&model.name),
    );
    for (field, len) in [
        ("sensor_names", n),
        ("sensor_units", n),
        ("input_names", m),
        ("input_units", m),
    ] {
        let _ = writeln!(c, "    .{field} = {},", array(field, len));
    }
    c.push_str("};\n\n");
    c.push_str(&reading(model, model_path)?);

    let string_bytes: usize = sensor_names
        .iter()
        .chain(&sensor_units)
        .chain(&input_names)
        .chain(&input_units)
        .map(|s| s.len() + 1 + size_of::<*const u8>())
        .sum();
    let header = format!(
        "/* The aerofdi model `{name}` (XXH64 {hash:016x}) as C data, written by `aerofdi export`.\n \
         * Do not edit: export the model again.\n *\n \
         * {n} sensors, {m} inputs: {data} bytes of numbers and {string_bytes} of names and units\n \
         * (with their pointers, on this 64-bit host). */\n\
         #ifndef AEROFDI_MODEL_H\n#define AEROFDI_MODEL_H\n\n#include \"aerofdi.h\"\n\n\
         #ifdef __cplusplus\nextern \"C\" {{\n#endif\n\n\
         #define AEROFDI_MODEL_N {n}\n#define AEROFDI_MODEL_M {m}\n\
         /* XXH64 of the model file's JSON, as the reports print it. */\n\
         #define AEROFDI_MODEL_HASH \"{hash:016x}\"\n\n\
         /* The model, for aerofdi_monitor_size and aerofdi_monitor_init. */\n\
         extern const AerofdiModel aerofdi_model;\n\n{READING_TYPES}\n\
         /* How `aerofdi monitor` reads a flight of this model. */\n\
         extern const AerofdiReading aerofdi_model_reading;\n\n\
         #ifdef __cplusplus\n}}\n#endif\n\n#endif\n",
        name = comment_safe(&model.name),
        data = total_doubles * size_of::<f64>(),
    );
    Ok(CSource { header, source: c })
}

/// The C types of a flight's reading, declared in the model's header.
const READING_TYPES: &str = "\
/* A signal's column in a flight table: value = raw * scale + offset (raw when scale is 1 and
 * offset 0). */
typedef struct AerofdiColumn {
    const char *name;
    double scale;
    double offset;
} AerofdiColumn;

typedef enum AerofdiComparison {
    AEROFDI_GREATER,
    AEROFDI_GREATER_EQUAL,
    AEROFDI_LESS,
    AEROFDI_LESS_EQUAL
} AerofdiComparison;

/* A condition of the sample rule on a converted column value (false on NaN). */
typedef struct AerofdiCondition {
    size_t column;
    AerofdiComparison comparison;
    double value;
} AerofdiCondition;

/* The columns are the n sensors, the m inputs (model order), then further configured signals
 * and sample-rule columns; every one must be in a flight's header. A row is given to the
 * monitor when all conditions hold. */
typedef struct AerofdiReading {
    const char *time_column;
    size_t columns_len;
    const AerofdiColumn *columns;
    size_t conditions_len;
    const AerofdiCondition *conditions;
} AerofdiReading;
";

/// `aerofdi_model_reading` and its arrays.
fn reading(model: &ModelFile, model_path: &Path) -> Result<String> {
    let plan = Plan::of(&model.config);
    let mut c = String::new();
    let _ = writeln!(
        c,
        "static const AerofdiColumn columns[{}] = {{",
        plan.wanted.len()
    );
    for w in &plan.wanted {
        let what = format!("the scale or offset of `{}`", w.name);
        let scale = c_double(w.source.scale)
            .ok_or_else(|| not_finite(model_path, &what, w.source.scale))?;
        let offset = c_double(w.source.offset)
            .ok_or_else(|| not_finite(model_path, &what, w.source.offset))?;
        let _ = writeln!(
            c,
            "    {{{}, {scale}, {offset}}},",
            c_string(w.source_name())
        );
    }
    c.push_str("};\n\n");
    let conditions = model
        .sample_rule
        .as_ref()
        .map_or(&[][..], |rule| &rule.conditions[..]);
    if conditions.len() != plan.rule.len() {
        return Err(Error::model(model_path, ModelErrorKind::RuleDiffers));
    }
    if !conditions.is_empty() {
        let _ = writeln!(
            c,
            "static const AerofdiCondition conditions[{}] = {{",
            conditions.len()
        );
        for (condition, &column) in conditions.iter().zip(&plan.rule) {
            let comparison = match condition.comparison {
                Comparison::Greater => "AEROFDI_GREATER",
                Comparison::GreaterEqual => "AEROFDI_GREATER_EQUAL",
                Comparison::Less => "AEROFDI_LESS",
                Comparison::LessEqual => "AEROFDI_LESS_EQUAL",
            };
            let value = c_double(condition.value)
                .ok_or_else(|| not_finite(model_path, "a sample rule's value", condition.value))?;
            let _ = writeln!(c, "    {{{column}, {comparison}, {value}}},");
        }
        c.push_str("};\n\n");
    }
    let _ = writeln!(
        c,
        "const AerofdiReading aerofdi_model_reading = {{\n    .time_column = {},\n    \
         .columns_len = {},\n    .columns = columns,\n    .conditions_len = {},\n    \
         .conditions = {},\n}};",
        c_string(&plan.time_column),
        plan.wanted.len(),
        conditions.len(),
        if conditions.is_empty() {
            "NULL"
        } else {
            "conditions"
        },
    );
    Ok(c)
}

/// Writes [`HEADER_FILE`] and [`SOURCE_FILE`] of `model` into `dir` (created if missing), each
/// file whole (never over the model file); returns their paths.
pub fn write_c(model: &ModelFile, model_path: &Path, dir: &Path) -> Result<Vec<PathBuf>> {
    let source = c_source(model, model_path)?;
    if dir.exists() && !dir.is_dir() {
        return Err(Error::output(dir, OutputErrorKind::CFolderIsAFile));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    for name in [HEADER_FILE, SOURCE_FILE] {
        crate::output::refuse_inputs(&dir.join(name), &[model_path])?;
    }
    let staged = crate::output::StagedFiles::new(dir)?;
    let mut files = Vec::new();
    for (name, text) in [(HEADER_FILE, &source.header), (SOURCE_FILE, &source.source)] {
        let path = staged.path().join(name);
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
        files.push(path);
    }
    staged.commit(&files)
}

fn not_finite(model_path: &Path, what: &str, value: f64) -> Error {
    Error::model(
        model_path,
        ModelErrorKind::NotFiniteForC {
            what: what.to_string(),
            value,
        },
    )
}

/// `v` as a C `double` literal that reads back to the same bits; `None` for NaN.
fn c_double(v: f64) -> Option<String> {
    if v.is_nan() {
        None
    } else if v.is_infinite() {
        Some(if v > 0.0 { "INFINITY" } else { "-INFINITY" }.to_string())
    } else {
        // Debug is the shortest round-trip form, always with a `.` or an exponent.
        Some(format!("{v:?}"))
    }
}

/// `static const double name[len] = {…};` (nothing for an empty array: C has none).
fn c_doubles(name: &str, values: &[f64], model_path: &Path) -> Result<String> {
    if values.is_empty() {
        return Ok(String::new());
    }
    let mut c = format!("static const double {name}[{}] = {{", values.len());
    for (k, &v) in values.iter().enumerate() {
        let literal = c_double(v)
            .filter(|_| v != f64::INFINITY || name.ends_with("thresholds"))
            .ok_or_else(|| not_finite(model_path, &format!("{name}[{k}]"), v))?;
        c.push_str(if k % 4 == 0 { "\n    " } else { " " });
        c.push_str(&literal);
        c.push(',');
    }
    c.push_str("\n};\n\n");
    Ok(c)
}

/// `static const char *const name[len] = {…};` (nothing when empty).
fn c_strings(name: &str, strings: &[&str]) -> String {
    if strings.is_empty() {
        return String::new();
    }
    let items: Vec<String> = strings.iter().map(|s| c_string(s)).collect();
    format!(
        "static const char *const {name}[{}] = {{{}}};\n\n",
        strings.len(),
        items.join(", ")
    )
}

/// `text` as a C string literal: printable ASCII as is (but `"`, `\` and `?`, against trigraphs,
/// escaped), every other byte (UTF-8 included) as a three-digit octal escape.
fn c_string(text: &str) -> String {
    let mut c = String::from("\"");
    for &byte in text.as_bytes() {
        match byte {
            b'"' | b'\\' | b'?' => {
                c.push('\\');
                c.push(byte as char);
            }
            0x20..=0x7e => c.push(byte as char),
            _ => {
                let _ = write!(c, "\\{byte:03o}");
            }
        }
    }
    c.push('"');
    c
}

/// `text` for a C comment that compiles with `-Wall -Werror`: one line of printable characters
/// (control characters become spaces), no `*/` (it would end the comment), no `/*` (`-Wcomment`)
/// and no `??` (a trigraph, `-Wtrigraphs`): a space goes between the two characters of each.
fn comment_safe(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut previous = ' ';
    for c in text.chars() {
        let c = if c.is_control() { ' ' } else { c };
        if matches!((previous, c), ('*', '/') | ('/', '*') | ('?', '?')) {
            out.push(' ');
        }
        out.push(c);
        previous = c;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doubles_are_written_to_read_back_bit_for_bit() {
        for v in [
            0.0,
            -0.0,
            0.1,
            1.0 / 3.0,
            -2.5e-300,
            f64::MIN_POSITIVE / 3.0,
            f64::MAX,
            123456789.0,
            1e16,
        ] {
            let literal = c_double(v).unwrap();
            assert!(literal.contains(['.', 'e']), "{literal} is not a C double");
            assert_eq!(
                literal.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{literal}"
            );
        }
        assert_eq!(c_double(f64::INFINITY).as_deref(), Some("INFINITY"));
        assert_eq!(c_double(f64::NAN), None);
    }

    #[test]
    fn strings_are_escaped_for_c() {
        assert_eq!(c_string("alpha"), "\"alpha\"");
        assert_eq!(c_string("a\"b\\c??="), "\"a\\\"b\\\\c\\?\\?=\"");
        // °: UTF-8 C2 B0.
        assert_eq!(c_string("°C\n"), "\"\\302\\260C\\012\"");
        assert_eq!(comment_safe("a */ b\nc"), "a * / b c");
        assert_eq!(
            comment_safe("/*/ ??/ ???= \t\u{7}x"),
            "/ * / ? ?/ ? ? ?=   x"
        );
    }

    #[test]
    fn an_infinite_matrix_entry_is_refused_but_an_infinite_threshold_is_not() {
        let path = Path::new("m.json");
        assert!(c_doubles("direction_thresholds", &[1.0, f64::INFINITY], path).is_ok());
        let err = c_doubles("w", &[1.0, f64::INFINITY], path).unwrap_err();
        assert!(
            matches!(err.model_kind(), Some(ModelErrorKind::NotFiniteForC { what, value })
                if what == "w[1]" && *value == f64::INFINITY),
            "{err:?}"
        );
        assert_eq!(c_doubles("wu", &[], path).unwrap(), "");
    }
}
