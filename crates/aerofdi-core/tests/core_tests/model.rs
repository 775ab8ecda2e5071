//! Model validation: every rejection has its error, and a valid model is accepted.

use crate::common;

use aerofdi_core::{Error, Frame, Method, Monitor, PreparedModel, Storage};
use common::{TestModel, random_model};

fn prepare(t: &TestModel) -> Result<(), Error> {
    let mut buf = vec![0.0; PreparedModel::storage_len(t.n, t.m)];
    PreparedModel::new(&t.view(), &mut buf).map(|_| ())
}

#[test]
fn valid_models_are_accepted() {
    for (n, m) in [(2, 0), (3, 1), (12, 8), (14, 6)] {
        let t = random_model(n, m, n as u64);
        prepare(&t).unwrap();
        t.view().validate().unwrap();
    }
}

#[test]
fn each_defect_has_its_error() {
    let base = random_model(4, 2, 3);
    let check = |f: &dyn Fn(&mut TestModel), expected: Error| {
        let mut t = base.clone();
        f(&mut t);
        assert_eq!(prepare(&t).unwrap_err(), expected);
    };
    check(&|t| t.n = 1, Error::TooFewSensors { n: 1 });
    check(
        &|t| t.std_x.pop().map(drop).unwrap(),
        Error::Length {
            what: "std_x",
            expected: 4,
            found: 3,
        },
    );
    check(
        &|t| t.wu.push(0.0),
        Error::Length {
            what: "wu",
            expected: 8,
            found: 9,
        },
    );
    check(
        &|t| t.mean_u[1] = f64::NAN,
        Error::NonFinite { what: "mean_u" },
    );
    check(
        &|t| t.w_t[5] = f64::INFINITY,
        Error::NonFinite { what: "w_t" },
    );
    check(
        &|t| t.std_u[0] = 0.0,
        Error::NotPositive {
            what: "std_u",
            index: 0,
        },
    );
    check(
        &|t| t.std_x[3] = -1.0,
        Error::NotPositive {
            what: "std_x",
            index: 3,
        },
    );
    check(
        &|t| t.w[2 * 4 + 2] = 0.9,
        Error::NotUnitDiagonal { index: 2 },
    );
    check(&|t| t.s_r[1] += 1e-3, Error::NotSymmetric);
    check(
        &|t| {
            // Symmetric but indefinite: a negative diagonal entry.
            t.s_r[0] = -1.0;
        },
        Error::NotPositiveDefinite,
    );
    check(&|t| t.w_t[0] *= 1.01, Error::NotWhitening);
    check(
        &|t| t.std_x[0] = 1e-320,
        Error::NonFinite {
            what: "1 / std (std is subnormal)",
        },
    );
    check(&|t| t.w[1] = 1e200, Error::ZeroDirection { index: 1 });
    // Storage of the wrong size.
    let mut small = vec![0.0; PreparedModel::storage_len(4, 2) - 1];
    assert!(matches!(
        PreparedModel::new(&base.view(), &mut small),
        Err(Error::Length {
            what: "storage",
            ..
        })
    ));
}

#[test]
fn errors_display() {
    for e in [
        Error::TooFewSensors { n: 1 },
        Error::Length {
            what: "w",
            expected: 4,
            found: 3,
        },
        Error::NonFinite { what: "w" },
        Error::NotUnitDiagonal { index: 0 },
        Error::NotPositive {
            what: "std_x",
            index: 0,
        },
        Error::NotSymmetric,
        Error::NotPositiveDefinite,
        Error::NotWhitening,
        Error::ZeroDirection { index: 0 },
        Error::InvalidParameter { what: "alpha" },
        Error::UnknownMethod,
        Error::TimeNotFinite,
        Error::TimeNotAfter,
    ] {
        let text = e.to_string();
        assert!(!text.is_empty());
        let _: &dyn core::error::Error = &e;
    }
}

#[test]
fn storage_sizes() {
    assert_eq!(PreparedModel::storage_len(14, 6), 6 * 196 + 84 + 84 + 12);
    assert_eq!(Frame::len(14, 6), 62);
    assert_eq!(
        Monitor::storage_len(14, 6),
        PreparedModel::storage_len(14, 6) + 62 + 14 * 14
    );
    // Absurd sizes saturate instead of overflowing.
    assert_eq!(PreparedModel::storage_len(usize::MAX, 3), usize::MAX);
    assert_eq!(Monitor::storage_len(usize::MAX / 2, usize::MAX), usize::MAX);
    // The const-generic storage fits exactly.
    const LEN: usize = PreparedModel::storage_len(3, 1);
    let mut s = Storage::<LEN>::new();
    let t = random_model(3, 1, 8);
    let model = PreparedModel::new(&t.view(), s.as_mut_slice()).unwrap();
    assert_eq!((model.n(), model.m()), (3, 1));
    assert_eq!(model.std_x(), &t.std_x[..]);
}

#[test]
fn method_names_round_trip() {
    for m in Method::ALL {
        assert_eq!(m.as_str().parse::<Method>(), Ok(m));
        assert_eq!(m.to_string(), m.as_str());
        assert_eq!(Method::ALL[m.index()], m);
    }
    assert_eq!(
        Method::ALL.map(Method::as_str),
        ["maha-pr", "maha-tr", "rbe-pr", "rbe-tr"]
    );
    assert_eq!("Maha-Pr".parse::<Method>(), Err(Error::UnknownMethod));
    assert_eq!("".parse::<Method>(), Err(Error::UnknownMethod));
}
