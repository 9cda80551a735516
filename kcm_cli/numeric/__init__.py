"""Stage 4, numbers: results of the symbolic stages and numeric designs in, numeric
results out — witnesses of conditions, design checks, assembly modes, traced C-spaces, the
scenes that pictures show, and the dossier of an HTML report.

Everything evaluates the very KCM that is printed (`lambdified.NumericKCM`), is seeded
and deterministic, and stops at the command's `Deadline` (every long loop asks one
`work.Work`). numpy and scipy live here.

One of each: `solve.gauss_newton` is the only Newton iteration, `rank` the only rank and
σ_min rule. Then: `poses` (pose vectors modulo 2π), `refine` (a singular configuration
from a guess), `evaluate` (`jacobian --at`), `witness`, `check` with `distance`,
`check_system` and `check_result`, `assembly`, `continuation` and `cspace` (with sweeps),
`geometry` and `stress` (world places, self-stress as reactions), `scene`, `dossier`.
"""
