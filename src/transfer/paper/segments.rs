//! Segmentation of the components by the via-points (paper §3.1, Table 1; ALGORITHM.md §6).
//!
//! Via-points at times t_0 < … < t_{M−1} cut the time axis into M − 1 segments; segment m lies
//! between via-points m and m + 1. Component k belongs to the segment that contains its time
//! mean μ_t,k (a component whose μ_t sits exactly on a via time belongs to the earlier segment;
//! one before t_0 to the first segment, one after t_{M−1} to the last). A segment with one
//! component is Case 1, with several Case 2; mixed motions (B, D, P, Q, R) simply have both.
//! A segment with none cannot be adapted: [`TransferError::EmptySegment`] names its via-points.

use std::ops::Range;

use super::super::error::TransferError;

/// Which case a segment is (serialised as the number 1 or 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// One component between the via-points (Eqs. 5–9).
    One,
    /// Several components (pseudo via-points, Eqs. 11–14).
    Two,
}

impl serde::Serialize for Case {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(match self {
            Self::One => 1,
            Self::Two => 2,
        })
    }
}

/// The components of one segment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Segment {
    /// Segment index m: between via-points m and m + 1.
    pub index: usize,
    /// Its components (contiguous, since components are in time order).
    pub components: Range<usize>,
}

impl Segment {
    /// Case 1 or Case 2.
    pub fn case(&self) -> Case {
        if self.components.len() == 1 {
            Case::One
        } else {
            Case::Two
        }
    }
}

/// Splits components with time means `time_means` (increasing) among the segments of
/// `via_times` (increasing, at least two).
///
/// # Errors
/// [`TransferError::EmptySegment`] for the first segment that holds no component.
pub fn segment(via_times: &[f64], time_means: &[f64]) -> Result<Vec<Segment>, TransferError> {
    let n_seg = via_times.len() - 1;
    // Segment of component k: the number of inner via times strictly below μ_t,k.
    let seg_of = |mu: f64| via_times[1..n_seg].iter().filter(|&&t| t < mu).count();
    let mut segments: Vec<Segment> = (0..n_seg).map(|index| Segment { index, components: 0..0 }).collect();
    for (k, &mu) in time_means.iter().enumerate() {
        let s = &mut segments[seg_of(mu)];
        if s.components.is_empty() {
            s.components = k..k + 1;
        } else {
            s.components.end = k + 1;
        }
    }
    if let Some(s) = segments.iter().find(|s| s.components.is_empty()) {
        return Err(TransferError::EmptySegment {
            segment: s.index,
            via_before: s.index,
            via_after: s.index + 1,
            t_before: via_times[s.index],
            t_after: via_times[s.index + 1],
        });
    }
    Ok(segments)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn mixed_motion_splits_into_case1_and_case2() {
        let s = segment(&[0.0, 50.0, 200.0], &[25.0, 75.0, 125.0, 175.0]).unwrap();
        assert_eq!(s[0].components, 0..1);
        assert_eq!(s[0].case(), Case::One);
        assert_eq!(s[1].components, 1..4);
        assert_eq!(s[1].case(), Case::Two);
    }

    #[test]
    fn components_outside_the_via_times_join_the_end_segments() {
        let s = segment(&[10.0, 20.0, 30.0], &[5.0, 15.0, 35.0]).unwrap();
        assert_eq!(s[0].components, 0..2);
        assert_eq!(s[1].components, 2..3);
    }

    #[test]
    fn an_empty_segment_names_its_via_points() {
        let e = segment(&[0.0, 10.0, 20.0, 30.0], &[5.0, 25.0]).unwrap_err();
        assert_eq!(e, TransferError::EmptySegment { segment: 1, via_before: 1, via_after: 2, t_before: 10.0, t_after: 20.0 });
        assert!(e.to_string().contains("via-point 1") && e.to_string().contains("via-point 2"));
    }
}
