//! The published steps of MKT-GMM (paper §3.2–§3.4, Eqs. 3–14 and Appendix A), in the order a
//! transfer runs them: [`via`] (source via-point times), [`segments`] (components per segment,
//! Case 1 or 2), [`case1`] (Eqs. 5–9), [`case2`] (Eqs. 11–14, App. A), [`priors`] (Eq. 10) and
//! [`knowledge`] (Tables 3–5). The steps beyond the paper sit beside this folder, in
//! `transfer/`, each named; `"method": "mkt", "exact": false` runs these steps alone.

pub mod case1;
pub mod case2;
pub mod knowledge;
pub mod priors;
pub mod segments;
pub mod via;
