"""Regenerate the SYNTHETIC example samples from known true values.

Run:  python data/examples/make_synthetic.py

Writes ``synthetic_samples.csv`` (what a user would measure: true values plus Gaussian
noise of the stated errors, seed 20261213) and ``synthetic_truth.csv`` (the true values and
how each sample was made). None of these are real measurements.
"""

import csv
from pathlib import Path

import numpy as np

from phasefit import compute_member

HERE = Path(__file__).resolve().parent

# id, lattice written, family, omega0, apolar labyrinth, a (nm), unit, errors, extras
SPECS = [
    dict(sample="S1", lattice="tetragonal", family="ss", omega0=0.80, apolar="second", a=12.0,
         unit="nm", a_err=0.03, c_err=0.03, phi_err=0.008, chain_carbons=16,
         note="S'-S'' right branch, apolar = S''"),
    dict(sample="S2", lattice="P6/mmm", family="ht", omega0=0.95, apolar="first", a=14.0,
         unit="A", a_err=0.04, c_err=0.04, phi_err=0.008, chain_carbons=12,
         note="H'-T right branch, apolar = H'; lengths given in angstrom"),
    dict(sample="S3", lattice="123", family=None, c_over_a=0.86, phi=0.45, a=10.0, unit="nm",
         a_err=0.04, c_err=0.04, phi_err=0.02,
         note="not a family member: c/a = 0.86 lies above the S'-S'' maximum 0.783"),
    dict(sample="S4", lattice="unknown", family="ss", omega0=0.55, apolar="second", a=11.0,
         unit="nm", a_err=0.03, c_err=0.03, phi_err=0.01, chain_volume=0.35,
         chain_length=1.67, note="S'-S'' member with the lattice left unknown (both judged)"),
    dict(sample="S5", lattice="cubic", family=None, c_over_a=1.0, phi=0.5, a=9.0, unit="nm",
         a_err=0.05, c_err=0.05, phi_err=0.02, note="cubic: neither family applies"),
    dict(sample="S6", lattice="tetragonal", family="ss", omega0=0.35, apolar="first", a=9.5,
         unit="nm", a_err=0.04, c_err=0.05, ac_corr=0.5, phi_err=0.01,
         note="S'-S'' left branch, apolar = S', correlated a and c errors"),
    dict(sample="S7", lattice="tetragonal", family="ss", omega0=0.85, apolar="second", a=10.0,
         unit="nm", a_err=0.03, c_err=0.03, phi_err=0.02,
         note="S'-S'' right branch, apolar = S''; ambiguous by design: the left-branch member "
         "with the same c/a and the S' labyrinth apolar has nearly the same phi_apolar "
         "(0.597 vs 0.573), so the data cannot tell the two modes apart"),
]


def main():
    rng = np.random.default_rng(20261213)
    samples, truth = [], []
    for spec in SPECS:
        scale = 10.0 if spec["unit"] == "A" else 1.0            # nm -> written unit
        if spec["family"]:
            m = compute_member(spec["family"], spec["omega0"])
            ratio = m.c_over_a
            phi_apolar = m.phi if spec["apolar"] == "second" else 1 - m.phi
        else:
            ratio, phi_apolar = spec["c_over_a"], spec["phi"]
        a_true, c_true = spec["a"], spec["a"] * ratio
        rho = spec.get("ac_corr", 0.0)
        cov = np.array([[spec["a_err"] ** 2, rho * spec["a_err"] * spec["c_err"]],
                        [rho * spec["a_err"] * spec["c_err"], spec["c_err"] ** 2]])
        a_obs, c_obs = rng.multivariate_normal([a_true, c_true], cov)
        phi_obs = phi_apolar + spec["phi_err"] * rng.standard_normal()
        row = {"sample": spec["sample"], "lattice": spec["lattice"],
               "a": f"{a_obs * scale:.4f}", "a_err": f"{spec['a_err'] * scale:.4f}",
               "c": f"{c_obs * scale:.4f}", "c_err": f"{spec['c_err'] * scale:.4f}",
               "ac_corr": f"{rho:g}" if rho else "",
               "phi_apolar": f"{phi_obs:.4f}",
               "phi_err": f"{spec['phi_err']:.4f}", "unit": spec["unit"],
               "chain_carbons": spec.get("chain_carbons", ""),
               "chain_volume": spec.get("chain_volume", ""),
               "chain_length": spec.get("chain_length", "")}
        samples.append(row)
        truth.append({"sample": spec["sample"], "family": spec["family"] or "none",
                      "omega0": spec.get("omega0", ""), "apolar_labyrinth": spec.get("apolar", ""),
                      "a_nm": a_true, "c_nm": round(c_true, 6), "c_over_a": round(ratio, 6),
                      "phi_apolar": round(phi_apolar, 6), "note": spec["note"]})
    columns = ["sample", "lattice", "a", "a_err", "c", "c_err", "ac_corr", "phi_apolar",
               "phi_err", "unit", "chain_carbons", "chain_volume", "chain_length"]
    with (HERE / "synthetic_samples.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, columns)
        w.writeheader()
        w.writerows(samples)
    with (HERE / "synthetic_truth.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, list(truth[0]))
        w.writeheader()
        w.writerows(truth)


if __name__ == "__main__":
    main()
