"""An independent check of the optimal loop: the same problem solved by IPOPT through CasADi.

CasADi needs the kinematics as symbolic expressions, so this module restates eqs. (18) and (19)
for CasADi; it supports the paper's two robots only. It is a check, not a method of rik.
"""
from __future__ import annotations


import numpy as np

from ..core.result import clock
from ..core.robots import PlanarPendulum, Puma


def _casadi_fk(robot, q):
    import casadi as ca

    if isinstance(robot, PlanarPendulum):
        a = robot.a
        p1, p12, p123 = q[0], q[0] + q[1], q[0] + q[1] + q[2]
        return ca.vertcat(a[0] * ca.cos(p1) + a[1] * ca.cos(p12) + a[2] * ca.cos(p123),
                          a[0] * ca.sin(p1) + a[1] * ca.sin(p12) + a[2] * ca.sin(p123))  # eq. (18)
    if isinstance(robot, Puma):
        c1, s1, c2, s2 = ca.cos(q[0]), ca.sin(q[0]), ca.cos(q[1]), ca.sin(q[1])
        c23, s23 = ca.cos(q[1] + q[2]), ca.sin(q[1] + q[2])
        c4, s4, c5, s5 = ca.cos(q[3]), ca.sin(q[3]), ca.cos(q[4]), ca.sin(q[4])
        A = robot.a2 * c2 + robot.d4 * s23 + robot.d6 * (c4 * s5 * c23 + c5 * s23)
        B = robot.d2 + robot.d6 * s4 * s5
        z = -robot.a2 * s2 + robot.d4 * c23 + robot.d6 * (c5 * c23 - c4 * s5 * s23)
        return ca.vertcat(c1 * A - s1 * B, s1 * A + c1 * B, z)  # eq. (19)
    raise NotImplementedError(f"no CasADi kinematics for {robot.name}: the IPOPT check covers "
                              "the paper's pendulum and PUMA")


def ipopt_loop(robot, path, q0, warm, tol=1e-10):
    """Minimise Σ‖q_{i+1} − q_i‖² subject to k(q_i) = x(s_i) with IPOPT, from ``warm``'s grid.

    Returns (q, info): q (N+1, n) on warm's grid s, info with 'seconds' (the IPOPT solve
    alone, in CPU seconds as rik's loops: :func:`rik.core.result.clock`), 'build_seconds'
    (building the symbolic problem), 'iterations' and 'status'. Without CasADi, a
    ModuleNotFoundError that names the extra to install.
    """
    try:
        import casadi as ca
    except ImportError:
        raise ModuleNotFoundError("the IPOPT comparison needs CasADi: pip install 'rik[check]'",
                                  name="casadi") from None

    t0 = clock()
    s = warm.s
    N, n = len(s) - 1, robot.n_joints
    qs = ca.SX.sym("q", n)
    fk = ca.Function("fk", [qs], [_casadi_fk(robot, qs)])
    Q = ca.SX.sym("Q", n, N - 1)
    full = ca.horzcat(ca.DM(q0), Q, ca.DM(q0))
    diff = full[:, 1:] - full[:, :-1]
    objective = ca.sumsqr(diff)
    g = fk.map(N - 1)(Q) - ca.DM(path(s[1:-1]).T)
    nlp = {"x": ca.vec(Q), "f": objective, "g": ca.vec(g)}
    opts = {"ipopt.tol": tol, "ipopt.print_level": 0, "print_time": False,
            "ipopt.sb": "yes", "ipopt.max_iter": 500}
    solver = ca.nlpsol("rik_optimal", "ipopt", nlp, opts)
    build = clock() - t0
    x0 = warm.q[1:-1].T.ravel(order="F")
    t1 = clock()
    sol = solver(x0=x0, lbg=0, ubg=0)
    seconds = clock() - t1
    stats = solver.stats()
    Qv = np.array(sol["x"]).reshape(N - 1, n)
    return np.vstack([q0, Qv, q0]), {"seconds": seconds, "build_seconds": build,
                                     "iterations": int(stats.get("iter_count", -1)),
                                     "status": stats.get("return_status", "")}
