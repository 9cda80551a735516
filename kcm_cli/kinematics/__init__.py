"""Stage 2, kinematics: a `Mechanism` in; its graph, its KCM and the reduced system out.

`graph` finds the loop basis and the counts k, t, p, c, d, μ (Sec. 3); `joints` holds what
each joint kind brings (its two equations, Eqs. 4 and 10, its row labels, its statics
element, its angle branch, its slide roles, its assembly input); `pose` says which pose
parameter is an angle and places link frames (Eq. 1); `kcm` compiles F on the pose
parameters (θ, x, y) of every mobile link (Eqs. 11, 16) and its Jacobian JF (Eq. 8);
`reduction` eliminates unit pivots and angle branches, keeping the corank on the C-space
(Eqs. 12, 17). Purely symbolic.
"""
