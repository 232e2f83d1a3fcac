//! What a base sensor can and cannot tell apart. Two analyses with one rule (a column is kept
//! when the columns kept before it do not explain it, `independent_columns`), offsets first:
//!
//! - Structural, over random states: a base parameter whose column is a combination of the
//!   offset's columns (and those kept before it) is confounded with the offset at every state.
//!   The robot's total weight does not change with the pose, so it reads as an Fz offset; the
//!   base link's first moments read as Mx/My offsets. Only their sum is seen, whatever the log.
//! - In the data: a base parameter that this log does not excite apart from the others (only
//!   some joints moved) is not identifiable from it, though another log could fix it.
//!
//! Both are held at the file's values; the rest is the identifiable subset.

use dh_model::base_parameters::{independent_columns, random_stacked_regressor, BaseParameters};
use dh_model::chain::Chain;
use nalgebra::{DMatrix, DVector};

/// Sensor axes, as the report names them.
pub const AXES: [&str; 6] = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"];

/// A column is kept when what the kept ones leave of it is more than this fraction of it: far
/// above the rounding of an exact dependence (1e-13), far below any excitation that
/// identifies something.
const INDEPENDENT: f64 = 1e-8;

/// Random states of the structural analysis, and their seed.
const STATES: usize = 40;
const SEED: u64 = 0x0ff5_e7c0_4f0d;

/// A base parameter the offset hides: its index and the offset axes that explain its column.
#[derive(Clone, Debug, PartialEq)]
pub struct Confounded {
    pub parameter: usize,
    pub axes: Vec<usize>,
}

/// The base parameters whose columns the sensor offset explains at every state.
pub fn confounded_with_offset(chain: &Chain, analysis: &BaseParameters) -> Vec<Confounded> {
    let kept = analysis.kept();
    let p = kept.len();
    let states = STATES.max(p / 6 + 8);
    let full = random_stacked_regressor(chain, states, SEED);
    // Columns: the six offsets (unit in their axis's row of every state), then W_B.
    let stacked = DMatrix::from_fn(6 * states, 6 + p, |r, c| {
        if c < 6 {
            f64::from(u8::from(r % 6 == c))
        } else {
            full[(r, kept[c - 6])]
        }
    });
    confounded_columns(&stacked)
}

/// The columns after the first six of `stacked` (the offsets') that the offsets and the
/// columns before them explain: base parameter `c - 6` for column c, with its offset axes.
pub fn confounded_columns(stacked: &DMatrix<f64>) -> Vec<Confounded> {
    let (independent, dependent) = independent_columns(stacked, 0..stacked.ncols(), INDEPENDENT);
    dependent
        .into_iter()
        .filter(|&c| c >= 6)
        .map(|c| Confounded {
            parameter: c - 6,
            axes: explaining_offsets(stacked, &independent, c),
        })
        .collect()
}

/// The offset axes with a part in column `c` as a combination of the `independent` columns.
fn explaining_offsets(stacked: &DMatrix<f64>, independent: &[usize], c: usize) -> Vec<usize> {
    let basis = DMatrix::from_columns(
        &independent
            .iter()
            .map(|&k| stacked.column(k))
            .collect::<Vec<_>>(),
    );
    let target = stacked.column(c).clone_owned();
    let Ok(solution) = basis.clone().svd(true, true).solve(&target, 1e-12) else {
        return Vec::new();
    };
    let norm = target.norm();
    independent
        .iter()
        .zip(solution.iter())
        .filter(|&(&k, &a)| k < 6 && (a * stacked.column(k).norm()).abs() > 1e-9 * norm)
        .map(|(&k, _)| k)
        .collect()
}

/// The columns of a (weighted, triangular) data factor that the data identify, offered in
/// `order`, with the rest; each column scaled to unit norm first.
pub fn identifiable_columns(
    factor: &DMatrix<f64>,
    order: impl IntoIterator<Item = usize>,
) -> (Vec<usize>, Vec<usize>) {
    independent_columns(factor, order, INDEPENDENT)
}

/// Whether `c`, a linear function of `matrix`'s unknowns (its columns), is a combination of
/// its rows: what data of that form determine. Columns are scaled to unit norm first, so that
/// the units do not decide the rank.
pub fn in_row_space(matrix: &DMatrix<f64>, c: &DVector<f64>) -> bool {
    let scales: Vec<f64> = (0..matrix.ncols())
        .map(|k| match matrix.column(k).norm() {
            n if n > 0.0 => n,
            _ => 1.0,
        })
        .collect();
    let scaled = DMatrix::from_fn(matrix.nrows(), matrix.ncols(), |r, k| {
        matrix[(r, k)] / scales[k]
    });
    let v = DVector::from_fn(c.len(), |k, _| c[k] / scales[k]);
    let norm = v.norm();
    if norm == 0.0 {
        return true;
    }
    let svd = scaled.svd(false, true);
    let Some(v_t) = svd.v_t else {
        return false;
    };
    let largest = svd.singular_values.max();
    let mut rest = v.clone();
    for (k, &sigma) in svd.singular_values.iter().enumerate() {
        if sigma > 1e-9 * largest {
            let row = v_t.row(k).transpose();
            rest -= &row * row.dot(&v);
        }
    }
    rest.norm() <= 1e-6 * norm
}

/// "the Fz offset", "the Mx and My offsets".
pub fn offsets_in_words(axes: &[usize]) -> String {
    let names: Vec<&str> = axes.iter().map(|&a| AXES[a]).collect();
    match names.as_slice() {
        [] => "no offset".to_owned(),
        [one] => format!("the {one} offset"),
        [rest @ .., last] => format!("the {} and {last} offsets", rest.join(", ")),
    }
}

/// The condition number of `factor`'s columns `columns`, each scaled to unit norm (1 is ideal;
/// infinite when they are dependent).
pub fn condition_number(factor: &DMatrix<f64>, columns: &[usize]) -> f64 {
    if columns.is_empty() {
        return f64::INFINITY;
    }
    let scaled = DMatrix::from_fn(factor.nrows(), columns.len(), |r, k| {
        let norm = factor.column(columns[k]).norm();
        if norm > 0.0 {
            factor[(r, columns[k])] / norm
        } else {
            0.0
        }
    });
    let singular = scaled.singular_values();
    let (largest, smallest) = (singular.max(), singular.min());
    if smallest > 0.0 {
        largest / smallest
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dh_model::base_parameters::base_parameters;
    use dh_model::parse_robot;

    /// A turntable on a base link: the sensor reads the weight (the total mass M0 + M1) as an
    /// Fz offset would, and the base link's first moments MX0, MY0 as My and Mx offsets (a
    /// mass at x on the base plate tips the sensor about -y... by g m x, constant). Nothing
    /// else the joint moves is hidden.
    #[test]
    fn weight_and_the_base_links_moments_hide_behind_offsets() {
        let text = "name: turntable\nconvention: modified\n\
            base: {mass: 5, com: [0.1, 0.2, -0.1], inertia: {xx: 1, yy: 1, zz: 1}}\n\
            joints:\n  - {type: revolute, alpha: 0, a: 0, d: 0, theta: 0, \
            link: {mass: 3, com: [0.2, 0.1, 0.3], inertia: {xx: 0.2, yy: 0.3, zz: 0.25, xz: 0.01}}}\n";
        let robot = parse_robot("t.yaml", text).unwrap();
        let analysis = base_parameters(&robot);
        let formulas = analysis.formulas();
        let chain = Chain::without_regrouping(&robot);
        let mut found: Vec<(String, String)> = confounded_with_offset(&chain, &analysis)
            .into_iter()
            .map(|c| (formulas[c.parameter].clone(), offsets_in_words(&c.axes)))
            .collect();
        found.sort();
        assert_eq!(
            found,
            [
                ("M0 + M1".to_owned(), "the Fz offset".to_owned()),
                ("MX0".to_owned(), "the My offset".to_owned()),
                ("MY0".to_owned(), "the Mx offset".to_owned()),
            ]
        );
    }

    #[test]
    fn the_condition_number_of_orthogonal_and_dependent_columns() {
        let a = DMatrix::from_row_slice(3, 3, &[2.0, 0.0, 4.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((condition_number(&a, &[0, 1]) - 1.0).abs() < 1e-12);
        assert_eq!(condition_number(&a, &[0, 2]), f64::INFINITY);
        assert_eq!(offsets_in_words(&[3, 4]), "the Mx and My offsets");
        assert_eq!(offsets_in_words(&[2]), "the Fz offset");
    }
}
