"""Stage 3, the singular set: a `Mechanism` and its `KCM` in, an `Analysis` out.

Where a self-stress λ (λᵀJF = 0) can live (`supports`), what it forces on the poses and on
the design by statics (`statics`: one ± sum per loop, Eqs. 13, 14, 18, 19; `chains` where
loops meet, `elimination` their closed forms by two-force steps and the pinned resultant),
the components they make (`components`), the corank-2 sets (`corank2`,
Eq. 20), their factors (`factors`: sign families, the one "equal up to sign" key), the
orchestration (`analyse`) and the Gröbner cross-check (`crosscheck`). The result objects are
in `conditions`. Purely symbolic: no numbers are searched and nothing is printed here.
"""
