"""Stage 2, kinematics: a `Mechanism` in; its graph, its KCM and the reduced system out.

`graph` finds the loop basis and the counts k, t, p, c, d, μ (Sec. 3); `kcm` compiles the
constraint equations F of every joint on the pose parameters (θ, x, y) of every mobile link
(Eqs. 4, 10, 11, 16) and their Jacobian JF (Eq. 8); the reduction eliminates unit pivots and
P-joint angle branches, keeping the corank on the C-space (Eqs. 12, 17). Purely symbolic.
"""
