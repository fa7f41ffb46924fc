//! The Rust definitions of the FMI C types against the standard's own headers (`headers/`,
//! FMI 2.0.4 and 3.0.1), compiled by the system C compiler.
//!
//! A C file is written from the Rust side: for every typedef its size, alignment and kind
//! (pointer, floating point, signed or unsigned integer) as Rust has them; for both callback
//! structures their size and every field's offset and type; the enumerator values the
//! workspace uses; and every function and callback signature of the lists the exporter's
//! symbols and the importer's function pointers are generated from, as a typedef that
//! `__builtin_types_compatible_p` must find identical to the header's (`fmi2GetRealTYPE`, the
//! declared function `fmi2GetReal`, `fmi2CallbackLogger`, …). Compiling it with `-Werror`
//! against the headers is the check: a parameter of the wrong type, a missing `const`, a wrong
//! count, a field moved or a size that differs fails to compile, with a message naming it.
//! The lists are also compared with the headers' declarations, so that nothing the standard
//! declares goes unchecked. `a_wrong_signature_is_caught` shows the check can fail.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::mem::{align_of, offset_of, size_of};
use std::path::{Path, PathBuf};
use std::process::Command;

use slabtrack_fmi_types::signatures::{
    FMI2_CALLBACKS, FMI2_FUNCTIONS, FMI3_CALLBACKS, FMI3_FUNCTIONS, Signature,
};
use slabtrack_fmi_types::*;

fn headers() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("headers")
}

fn header_text(version: &str) -> String {
    let dir = headers().join(version);
    let mut text = String::new();
    for entry in std::fs::read_dir(&dir).expect("headers/ is in the repository") {
        let path = entry.unwrap().path();
        text.push_str(&std::fs::read_to_string(&path).unwrap());
        text.push('\n');
    }
    text
}

/// How Rust represents a type, as far as the C side can be asked about it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Pointer,
    Float,
    Signed,
    Unsigned,
}

trait RustKind {
    const KIND: Kind;
}

macro_rules! kinds {
    ($kind:ident: $($t:ty),*) => {$(impl RustKind for $t { const KIND: Kind = Kind::$kind; })*};
}
kinds!(Float: f32, f64);
kinds!(Signed: i8, i16, i32, i64);
kinds!(Unsigned: u8, u16, u32, u64, usize);
impl<T> RustKind for *mut T {
    const KIND: Kind = Kind::Pointer;
}
impl<T> RustKind for *const T {
    const KIND: Kind = Kind::Pointer;
}
macro_rules! fn_kinds {
    ($($a:ident)*) => {
        impl<R, $($a),*> RustKind for Option<unsafe extern "C" fn($($a),*) -> R> {
            const KIND: Kind = Kind::Pointer;
        }
    };
}
fn_kinds!();
fn_kinds!(A);
fn_kinds!(A B);
fn_kinds!(A B C D);
fn_kinds!(A B C D E F G H);
impl<R, A, B, C, D, E> RustKind for Option<unsafe extern "C" fn(A, B, C, D, E, ...) -> R> {
    const KIND: Kind = Kind::Pointer;
}

/// A typedef as Rust defines it.
struct TypeFact {
    name: &'static str,
    size: usize,
    align: usize,
    kind: Kind,
}

macro_rules! types {
    ($($t:ident),* $(,)?) => {
        vec![$(TypeFact {
            name: stringify!($t),
            size: size_of::<$t>(),
            align: align_of::<$t>(),
            kind: <$t as RustKind>::KIND,
        }),*]
    };
}

/// Every typedef of both standards that is not a structure.
fn type_facts() -> Vec<TypeFact> {
    types![
        fmi2Component,
        fmi2ComponentEnvironment,
        fmi2FMUstate,
        fmi2ValueReference,
        fmi2Real,
        fmi2Integer,
        fmi2Boolean,
        fmi2Char,
        fmi2String,
        fmi2Byte,
        fmi2Status,
        fmi2Type,
        fmi2StatusKind,
        fmi2CallbackLogger,
        fmi2CallbackAllocateMemory,
        fmi2CallbackFreeMemory,
        fmi2StepFinished,
        fmi3Instance,
        fmi3InstanceEnvironment,
        fmi3FMUState,
        fmi3ValueReference,
        fmi3Float32,
        fmi3Float64,
        fmi3Int8,
        fmi3UInt8,
        fmi3Int16,
        fmi3UInt16,
        fmi3Int32,
        fmi3UInt32,
        fmi3Int64,
        fmi3UInt64,
        fmi3Boolean,
        fmi3Char,
        fmi3String,
        fmi3Byte,
        fmi3Binary,
        fmi3Clock,
        fmi3Status,
        fmi3DependencyKind,
        fmi3IntervalQualifier,
        fmi3LogMessageCallback,
        fmi3ClockUpdateCallback,
        fmi3IntermediateUpdateCallback,
        fmi3LockPreemptionCallback,
        fmi3UnlockPreemptionCallback,
    ]
}

/// A structure: its name, size, alignment and fields (name, Rust type name, offset).
type StructFact = (
    &'static str,
    usize,
    usize,
    Vec<(&'static str, &'static str, usize)>,
);

fn struct_facts() -> Vec<StructFact> {
    macro_rules! fields {
        ($s:ident: $($f:ident: $t:ident),*) => {
            (stringify!($s), size_of::<$s>(), align_of::<$s>(), vec![$((stringify!($f), stringify!($t), offset_of!($s, $f))),*])
        };
    }
    vec![
        fields!(fmi2CallbackFunctions:
            logger: fmi2CallbackLogger,
            allocateMemory: fmi2CallbackAllocateMemory,
            freeMemory: fmi2CallbackFreeMemory,
            stepFinished: fmi2StepFinished,
            componentEnvironment: fmi2ComponentEnvironment),
        fields!(fmi2EventInfo:
            newDiscreteStatesNeeded: fmi2Boolean,
            terminateSimulation: fmi2Boolean,
            nominalsOfContinuousStatesChanged: fmi2Boolean,
            valuesOfContinuousStatesChanged: fmi2Boolean,
            nextEventTimeDefined: fmi2Boolean,
            nextEventTime: fmi2Real),
    ]
}

/// The enumerator values the workspace defines, with the header's enumerator.
fn enumerators() -> Vec<(&'static str, i64)> {
    let mut v = Vec::new();
    for (prefix, pending) in [("fmi2", true), ("fmi3", false)] {
        for (name, value) in [
            ("OK", OK),
            ("Warning", WARNING),
            ("Discard", DISCARD),
            ("Error", ERROR),
            ("Fatal", FATAL),
        ] {
            v.push((leak(format!("{prefix}{name}")), i64::from(value)));
        }
        if pending {
            v.push(("fmi2Pending", i64::from(PENDING)));
        }
    }
    v.extend([
        ("fmi2ModelExchange", i64::from(FMI2_MODEL_EXCHANGE)),
        ("fmi2CoSimulation", i64::from(FMI2_COSIMULATION)),
        ("fmi2DoStepStatus", i64::from(FMI2_DO_STEP_STATUS)),
        ("fmi2PendingStatus", i64::from(FMI2_PENDING_STATUS)),
        (
            "fmi2LastSuccessfulTime",
            i64::from(FMI2_LAST_SUCCESSFUL_TIME),
        ),
        ("fmi2Terminated", i64::from(FMI2_TERMINATED)),
        ("fmi3Dependent", i64::from(FMI3_DEPENDENT)),
    ]);
    v
}

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// A Rust type as the list spells it, in C.
fn c_type(rust: &str) -> String {
    let t = rust
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .replace("* const", "*const")
        .replace("* mut", "*mut");
    let t = t.trim();
    if let Some(inner) = t.strip_prefix("*const") {
        return format!("{} const*", c_type(inner));
    }
    if let Some(inner) = t.strip_prefix("*mut") {
        return format!("{}*", c_type(inner));
    }
    let last = t.rsplit("::").next().unwrap().trim();
    match last {
        "()" => "void".into(),
        "usize" => "size_t".into(),
        "c_char" => "char".into(),
        "c_void" => "void".into(),
        name if name.starts_with("fmi2") || name.starts_with("fmi3") => name.into(),
        other => panic!("no C spelling for the Rust type {other:?} (in {rust:?})"),
    }
}

fn c_params(s: &Signature) -> String {
    let mut p: Vec<String> = s.params.iter().map(|t| c_type(t)).collect();
    if s.variadic {
        p.push("...".into());
    }
    if p.is_empty() {
        "void".into()
    } else {
        p.join(", ")
    }
}

/// Names of the C enum typedefs of a header text (`typedef enum { … } NAME;`).
fn enum_typedefs(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find("typedef enum") {
        rest = &rest[i..];
        let close = rest.find('}').expect("enum body");
        let semi = rest[close..].find(';').expect("enum name") + close;
        out.insert(rest[close + 1..semi].trim().to_owned());
        rest = &rest[semi..];
    }
    out
}

/// The C file: includes the headers, then asserts every fact of the Rust side.
fn c_source(functions: &[&[Signature]], callbacks: &[&[Signature]]) -> String {
    let enums: BTreeSet<String> = enum_typedefs(&header_text("fmi2"))
        .into_iter()
        .chain(enum_typedefs(&header_text("fmi3")))
        .collect();
    let mut c = String::from(
        "#include <stddef.h>\n#include <stdint.h>\n#include <stdbool.h>\n\
         #include \"fmi2Functions.h\"\n#include \"fmi3Functions.h\"\n\n",
    );
    for t in type_facts() {
        let n = t.name;
        writeln!(
            c,
            "_Static_assert(sizeof({n}) == {}, \"{n}: Rust size {}\");",
            t.size, t.size
        )
        .unwrap();
        writeln!(
            c,
            "_Static_assert(_Alignof({n}) == {}, \"{n}: Rust alignment {}\");",
            t.align, t.align
        )
        .unwrap();
        // __builtin_classify_type: 1 integer (after promotion: also char, bool, enum), 5 pointer,
        // 8 floating point.
        let (class, sign) = match t.kind {
            Kind::Pointer => (5, None),
            Kind::Float => (8, None),
            // A C enum is an integer the compiler may make unsigned; its values are checked
            // below instead of its sign.
            Kind::Signed if enums.contains(n) => (1, None),
            Kind::Signed => (1, Some(true)),
            Kind::Unsigned => (1, Some(false)),
        };
        writeln!(
            c,
            "_Static_assert(__builtin_classify_type(({n})0) == {class}, \"{n}: Rust {:?}\");",
            t.kind
        )
        .unwrap();
        if let Some(signed) = sign {
            writeln!(
                c,
                "_Static_assert((({n})-1 < ({n})0) == {}, \"{n}: Rust {:?}\");",
                u8::from(signed),
                t.kind
            )
            .unwrap();
        }
    }
    for (s, size, align, fields) in struct_facts() {
        writeln!(
            c,
            "_Static_assert(sizeof({s}) == {size}, \"{s}: Rust size {size}\");"
        )
        .unwrap();
        writeln!(
            c,
            "_Static_assert(_Alignof({s}) == {align}, \"{s}: Rust alignment {align}\");"
        )
        .unwrap();
        for (f, ty, offset) in fields {
            writeln!(
                c,
                "_Static_assert(offsetof({s}, {f}) == {offset}, \"{s}.{f}: Rust offset {offset}\");"
            )
            .unwrap();
            writeln!(
                c,
                "_Static_assert(__builtin_types_compatible_p(__typeof__((({s}*)0)->{f}), {ty}), \"{s}.{f}: Rust type {ty}\");"
            )
            .unwrap();
        }
    }
    for (name, value) in enumerators() {
        writeln!(
            c,
            "_Static_assert({name} == {value}, \"{name}: Rust value {value}\");"
        )
        .unwrap();
    }
    for list in callbacks {
        for s in *list {
            let n = s.name;
            writeln!(c, "typedef {} (*rust_{n})({});", c_type(s.ret), c_params(s)).unwrap();
            writeln!(
                c,
                "_Static_assert(__builtin_types_compatible_p(rust_{n}, {n}), \"callback {n}: the Rust signature differs from the header's\");"
            )
            .unwrap();
        }
    }
    for list in functions {
        for s in *list {
            let (n, ty) = (s.name, s.type_name);
            writeln!(c, "typedef {} rust_{n}({});", c_type(s.ret), c_params(s)).unwrap();
            writeln!(
                c,
                "_Static_assert(__builtin_types_compatible_p(rust_{n}*, {ty}*), \"function {n}: the Rust signature differs from {ty}\");"
            )
            .unwrap();
            writeln!(
                c,
                "_Static_assert(__builtin_types_compatible_p(__typeof__(&{n}), rust_{n}*), \"function {n}: the Rust signature differs from the header's declaration\");"
            )
            .unwrap();
        }
    }
    c
}

/// Compiles `source` against the headers; the compiler's messages on failure.
fn compile(source: &str, name: &str) -> Result<(), String> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmi-abi");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}.c"));
    std::fs::write(&file, source).unwrap();
    let target = env!("FMI_TYPES_TARGET");
    let compiler = cc::Build::new()
        .cargo_metadata(false)
        .opt_level(0)
        .debug(false)
        .target(target)
        .host(target)
        .get_compiler();
    let out = Command::new(compiler.path())
        .args(["-std=c11", "-fsyntax-only", "-Werror", "-Wall"])
        .arg("-I")
        .arg(headers().join("fmi2"))
        .arg("-I")
        .arg(headers().join("fmi3"))
        .arg(&file)
        .output()
        .expect("run the C compiler");
    if out.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).into_owned())
    }
}

#[test]
fn the_rust_types_and_signatures_match_the_standard_headers() {
    let source = c_source(
        &[FMI2_FUNCTIONS, FMI3_FUNCTIONS],
        &[FMI2_CALLBACKS, FMI3_CALLBACKS],
    );
    if let Err(messages) = compile(&source, "abi") {
        panic!("the FMI C types differ from the standard's headers:\n{messages}");
    }
    let fields: usize = struct_facts().iter().map(|s| s.3.len()).sum();
    println!(
        "checked against the headers: {} typedefs, {} structures ({fields} fields), {} enumerator \
         values, {} callback types, {} FMI 2.0 and {} FMI 3.0 functions",
        type_facts().len(),
        struct_facts().len(),
        enumerators().len(),
        FMI2_CALLBACKS.len() + FMI3_CALLBACKS.len(),
        FMI2_FUNCTIONS.len(),
        FMI3_FUNCTIONS.len()
    );
}

/// Every function type, typedef and structure the headers declare is in the lists checked.
#[test]
fn the_lists_cover_every_declaration_of_the_headers() {
    for (version, functions) in [("fmi2", FMI2_FUNCTIONS), ("fmi3", FMI3_FUNCTIONS)] {
        let text = header_text(version);
        let declared: BTreeSet<String> = text
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .filter(|w| w.starts_with(version) && w.ends_with("TYPE"))
            .map(str::to_owned)
            .collect();
        let listed: BTreeSet<String> = functions.iter().map(|s| s.type_name.to_owned()).collect();
        assert_eq!(
            declared.difference(&listed).collect::<Vec<_>>(),
            Vec::<&String>::new(),
            "{version}: function types the headers declare that the list lacks"
        );
        assert_eq!(
            declared, listed,
            "{version}: the list names types the headers lack"
        );
        for s in functions {
            assert_eq!(format!("{}TYPE", s.name), s.type_name);
        }

        // typedef names: `typedef … NAME;`, `typedef … (*NAME)(…);`, `typedef struct|enum {…} NAME;`.
        let mut typedefs = BTreeSet::new();
        for part in text.split("typedef").skip(1) {
            let body = part.trim_start();
            let name = if body.starts_with("struct") || body.starts_with("enum") {
                let close = body.find('}').expect("a braced body");
                body[close + 1..].split(';').next().unwrap().trim()
            } else {
                let statement = body.split(';').next().unwrap();
                if let Some(p) = statement.find("(*") {
                    statement[p + 2..].split(')').next().unwrap().trim()
                } else if statement.contains('(') {
                    continue; // a function type: checked above
                } else {
                    statement.split_whitespace().last().unwrap()
                }
            };
            typedefs.insert(name.to_owned());
        }
        assert!(
            typedefs.contains(&format!("{version}String")) && typedefs.len() >= 15,
            "{version}: the scan of the headers found only {typedefs:?}"
        );
        let checked: BTreeSet<&str> = type_facts()
            .iter()
            .map(|t| t.name)
            .chain(struct_facts().iter().map(|s| s.0))
            .collect();
        for name in &typedefs {
            assert!(
                checked.contains(name.as_str()),
                "{version}: the headers declare {name}, which the ABI test does not check"
            );
        }
    }
}

/// The check is not vacuous: a parameter type changed, a const dropped or a size misstated
/// fails to compile, naming what differs.
#[test]
fn a_wrong_signature_is_caught() {
    let with = |params: &'static [&'static str]| -> Vec<Signature> {
        FMI2_FUNCTIONS
            .iter()
            .map(|s| {
                if s.name == "fmi2GetReal" {
                    Signature { params, ..*s }
                } else {
                    *s
                }
            })
            .collect()
    };
    let wrong_type = with(&[
        "fmi2Component",
        "*const fmi2ValueReference",
        "usize",
        "*mut fmi2Integer",
    ]);
    let e = compile(&c_source(&[&wrong_type], &[]), "wrong_type").unwrap_err();
    assert!(e.contains("function fmi2GetReal"), "{e}");
    let no_const = with(&[
        "fmi2Component",
        "*mut fmi2ValueReference",
        "usize",
        "*mut fmi2Real",
    ]);
    let e = compile(&c_source(&[&no_const], &[]), "no_const").unwrap_err();
    assert!(e.contains("function fmi2GetReal"), "{e}");
    let one_less = with(&[
        "fmi2Component",
        "*const fmi2ValueReference",
        "*mut fmi2Real",
    ]);
    let e = compile(&c_source(&[&one_less], &[]), "one_less").unwrap_err();
    assert!(e.contains("function fmi2GetReal"), "{e}");
    let logger = [Signature {
        params: &[
            "fmi2ComponentEnvironment",
            "fmi2String",
            "fmi2Status",
            "fmi2String",
        ],
        ..FMI2_CALLBACKS[0]
    }];
    let e = compile(&c_source(&[], &[&logger]), "logger").unwrap_err();
    assert!(e.contains("callback fmi2CallbackLogger"), "{e}");
}
