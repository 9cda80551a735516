"""Stage 3, the singular set: a `Mechanism` and its `KCM` in, an `Analysis` out.

Where a self-stress λ (λᵀJF = 0) can live (`supports`), what it forces on the poses and on
the design by statics (`statics`: one ± sum per loop, Eqs. 13, 14, 18, 19; chain systems
where loops meet), the corank-2 sets (Eq. 20), and the Gröbner cross-check. Purely
symbolic: no numbers are searched and nothing is printed here.
"""
