"""Stage 4, numbers: results of the symbolic stages and numeric designs in, numeric
results out — witnesses of conditions, design checks, assembly modes, traced C-spaces, and
the scenes that pictures show.

Everything evaluates the very KCM that is printed (`lambdified.NumericKCM`), is seeded
and deterministic, and stops at the command's `Deadline`. numpy and scipy live here.
"""
