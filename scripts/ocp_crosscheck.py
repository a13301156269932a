#!/usr/bin/env python3
"""CasADi + IPOPT side of the OCP cross-check.

Reads the problem specs written by `controller/examples/ocp_crosscheck.rs`, rebuilds the
identical LGR-transcribed NLP node for node (same variable layout, same LGR data, the model
equations re-implemented in CasADi symbolics), solves it with IPOPT (exact Hessian, MUMPS),
times repeated solves and compares with our SQP's result.
"""
import glob
import json
import os
import math
import statistics
import sys
import time

import casadi as ca
import numpy as np


def num(v):
    if v == "inf":
        return math.inf
    if v == "-inf":
        return -math.inf
    return float(v)


# ---------------------------------------------------------------- vehicle models (Ch. 2.3)
def fz0s(p):
    L = p["lf"] + p["lr"]
    f = p["sprung_mass"] * p["g"] * p["lr"] / L + 2 * p["unsprung_mass"] * p["g"]  # (2.43)
    r = p["sprung_mass"] * p["g"] * p["lf"] / L + 2 * p["unsprung_mass"] * p["g"]  # (2.44)
    return f, r


def cornering_stiffness(t, fz):
    return ca.sin(2 * ca.atan(fz / (t["fz0"] * t["pky2"]))) * (t["pky1"] * t["fz0"])


def pacejka(t, fz, alpha):  # (2.35)-(2.36)
    dfz = (fz - t["fz0"]) / t["fz0"]
    C = t["pcy1"]
    D = (dfz * t["pdy2"] + t["pdy1"]) * fz
    E = dfz * t["pey2"] + t["pey1"]
    B = cornering_stiffness(t, fz) / (D * C)
    x = B * alpha
    return ca.sin(ca.atan(x - E * (x - ca.atan(x))) * C) * D


def axle_force(kind, t, fz, alpha):
    half = fz * 0.5
    if kind == "Linear":
        return cornering_stiffness(t, half) * alpha * 2
    return pacejka(t, half, alpha) * 2


def aero_transfer(veh, U):  # the drag's pitch couple h_CG F_aero / L (VehicleParams::aero_transfer)
    if not veh.get("aero_load_transfer", False):
        return 0.0
    p = veh["params"]
    return U * U * (0.5 * p["air_density"] * p["drag_area"] * p["h_cg"] / (p["lf"] + p["lr"]))


def axle_forces(veh, U, V, r, delta, ax):
    p = veh["params"]
    af = ca.atan((V + r * p["lf"]) / U) - delta  # (2.39)
    ar = ca.atan((V - r * p["lr"]) / U)  # (2.40)
    fzf, fzr = fz0s(p)
    if veh["load_transfer"]:
        d = (ax - V * r) * p["k_zx"] + aero_transfer(veh, U)  # (2.47)-(2.48)
        fzf = fzf - d
        fzr = fzr + d
    return axle_force(veh["tire"], p["tire"], fzf, af), axle_force(veh["tire"], p["tire"], fzr, ar)


def dyn_2dof(veh, x, u):  # (5.9)
    p = veh["params"]
    psi, V, r, delta = x[2], x[3], x[4], x[5]
    U0 = veh["u0"]
    fyf, fyr = axle_forces(veh, U0, V, r, delta, 0.0)
    lat = V + r * p["lf"]
    return [ca.cos(psi) * U0 - lat * ca.sin(psi), ca.sin(psi) * U0 + lat * ca.cos(psi), r,
            (fyf + fyr) / p["mass"] - r * U0, (fyf * p["lf"] - fyr * p["lr"]) / p["izz"], u[0]]


def dyn_3dof(veh, x, u):  # (6.11)
    p = veh["params"]
    psi, U, V, r, delta, ax = x[2], x[3], x[4], x[5], x[6], x[7]
    fyf, fyr = axle_forces(veh, U, V, r, delta, ax)
    lat = V + r * p["lf"]
    return [U * ca.cos(psi) - lat * ca.sin(psi), U * ca.sin(psi) + lat * ca.cos(psi), r, ax,
            (fyf + fyr) / p["mass"] - U * r, (fyf * p["lf"] - fyr * p["lr"]) / p["izz"], u[0], u[1]]


def rear_loads(veh, x):  # (6.22)-(6.26)
    p = veh["params"]
    U, V, r, delta, ax = x[3], x[4], x[5], x[6], x[7]
    fyf, fyr = axle_forces(veh, U, V, r, delta, ax)
    dfx = (ax - V * r) * p["k_zx"] + (aero_transfer(veh, U) if veh["load_transfer"] else 0.0)
    dfy = (fyf + fyr) * (p["k_zyr"] / p["mass"])
    base = (dfx + fz0s(p)[1]) * 0.5
    return base - dfy, base + dfy


def poly3(c, u):
    return ((u * c[0] + c[1]) * u + c[2]) * u + c[3]


def region(x, y, prm):
    return [x * prm[k] + y * prm[k + 1] - prm[k + 2] for k in range(0, len(prm) - len(prm) % 3, 3)]


def dist_heading(t, s0, eps, w_psi, x, y, psi):  # (5.13)-(5.16)
    dx = -x + t["x"]
    dy = -y + t["y"]
    sf = ca.sqrt(dx * dx + dy * dy + eps * eps)
    e = psi - ca.atan2(dy, dx)
    diff = ca.atan2(ca.sin(e), ca.cos(e))
    return sf / s0 + diff * diff * w_psi


def line_term(t, x, y):  # (5.19)-(5.20)
    h = t.get("heading")
    if h is None:
        return 0.0
    la, lb, lc = math.sin(h), -math.cos(h), -math.sin(h) * t["x"] + math.cos(h) * t["y"]
    v = x * la + y * lb + lc
    return v * v


class DoubleIntegrator:
    def __init__(self, m):
        self.m = m
        self.fixed = [(i, v) for i, v in enumerate(m["final_state"]) if v is not None]

    def dynamics(self, x, u, p):
        return [x[1], u[0]]

    def n_path(self, p):
        return 0

    def path(self, x, u, p):
        return []

    def path_bounds(self, p):
        return [], []

    def lagrange(self, x, u, p):
        return u[0] * u[0] * (0.5 * self.m["w_u"])

    def mayer(self, x0, xf, tp):
        return tp * self.m["w_time"]

    def events(self, x0, xf, tp):
        return [xf[i] for i, _ in self.fixed]


class ConstantSpeed:
    def __init__(self, m):
        self.m = m

    def dynamics(self, x, u, p):
        return dyn_2dof(self.m["vehicle"], x, u)

    def n_path(self, p):
        return len(p) // 3

    def path(self, x, u, p):
        return region(x[0], x[1], p)

    def path_bounds(self, p):
        n = len(p) // 3
        return [-math.inf] * n, [0.0] * n

    def lagrange(self, x, u, p):
        m = self.m
        return (u[0] * u[0] + x[5] * x[5] * m["w_delta"]) * m["w_cf"] + line_term(m["target"], x[0], x[1]) * m["w_dt"]

    def mayer(self, x0, xf, tp):
        m = self.m
        if m["target"]["in_range"]:
            return 0.0
        return dist_heading(m["target"], m["s0"], m["eps"], m["w_psi"], xf[0], xf[1], xf[2])

    def events(self, x0, xf, tp):
        return [xf[0], xf[1]] if self.m["target"]["in_range"] else []


class VariableSpeed:
    def __init__(self, m):
        self.m = m

    def dynamics(self, x, u, p):
        return dyn_3dof(self.m["vehicle"], x, u)

    def n_path(self, p):  # p = [rear-load floor kN, A1, B1, C1, ...]
        return 4 + (len(p) - 1) // 3

    def path(self, x, u, p):
        veh = self.m["vehicle"]
        rl, rr = rear_loads(veh, x)
        pv = veh["params"]
        return [rl * 1e-3, rr * 1e-3, x[7] - poly3(pv["ax_max_poly"], x[3]), poly3(pv["ax_min_poly"], x[3]) - x[7]] + region(x[0], x[1], p[1:])

    def lagrange(self, x, u, p):
        m = self.m
        rl, rr = rear_loads(m["vehicle"], x)
        soft = ca.tanh((rl - m["fz_a"]) / (-m["fz_b"])) + ca.tanh((rr - m["fz_a"]) / (-m["fz_b"])) + 2.0  # 1 + tanh per tire
        cf = x[6] * x[6] * m["w_delta"] + u[0] * u[0] * m["w_gamma"] + u[1] * u[1] * m["w_j"]
        return line_term(m["target"], x[0], x[1]) * m["w_dt"] + soft * m["w_fz"] + cf * m["w_cf"]

    def mayer(self, x0, xf, tp):
        m = self.m
        t = tp * m["w_t"]
        if m["target"]["in_range"]:
            return t
        return dist_heading(m["target"], m["s0"], m["eps"], m["w_psi"], xf[0], xf[1], xf[2]) + t

    def events(self, x0, xf, tp):
        m = self.m
        e = [xf[3]]
        if m["lidar_range"] is not None:
            dx, dy = xf[0] - x0[0], xf[1] - x0[1]
            e.append((dx * dx + dy * dy) * 1e-4)
        if m["target"]["in_range"]:
            e += [xf[0], xf[1]]
        return e


MODELS = {"double_integrator": DoubleIntegrator, "constant_speed": ConstantSpeed, "variable_speed": VariableSpeed}


def transcribe(spec):
    """The NLP of controller/src/ocp/transcription.rs, same variable and row order."""
    model = MODELS[spec["kind"]](spec["model"])
    nx, nu = spec["nx"], spec["nu"]
    n = len(spec["x0"])
    w = ca.SX.sym("w", n)
    g = []
    obj = 0
    var = 0
    layout = []
    for ph in spec["phases"]:
        n_col = sum(len(iv["nodes"]) for iv in ph["intervals"])
        layout.append((var, n_col))
        var += n_col * (nx + nu) + nx + 1
    assert var == n, (var, n)

    def xi(k, p):
        return layout[k][0] + p * (nx + nu)

    def ti(k):
        return layout[k][0] + layout[k][1] * (nx + nu) + nx

    for k, ph in enumerate(spec["phases"]):
        prm = ph["params"]
        T = w[ti(k)]
        first = 0
        for iv in ph["intervals"]:
            nn = len(iv["nodes"])
            D = np.array(iv["diff"]).reshape(nn, nn + 1)
            s = 0.5 * iv["frac"]
            for kk in range(nn):
                p = first + kk
                x = [w[xi(k, p) + e] for e in range(nx)]
                u = [w[xi(k, p) + nx + e] for e in range(nu)]
                f = model.dynamics(x, u, prm)
                for d in range(nx):
                    acc = 0
                    for sp in range(nn + 1):
                        acc = acc + D[kk, sp] * w[xi(k, first + sp) + d]
                    g.append(acc - s * T * f[d])
                g += model.path(x, u, prm)
                obj = obj + s * T * iv["weights"][kk] * model.lagrange(x, u, prm)
            first += nn
        if ph["constrain_end"]:
            xe = [w[xi(k, layout[k][1]) + e] for e in range(nx)]
            ul = [w[xi(k, layout[k][1] - 1) + nx + e] for e in range(nu)]
            g += model.path(xe, ul, prm)
    for k in range(len(spec["phases"]) - 1):
        for d in range(nx):
            g.append(w[xi(k, layout[k][1]) + d] - w[xi(k + 1, 0) + d])
    tp = sum(w[ti(k)] for k in range(len(spec["phases"])))
    g.append(tp)
    x0 = [w[xi(0, 0) + e] for e in range(nx)]
    last = len(spec["phases"]) - 1
    xf = [w[xi(last, layout[last][1]) + e] for e in range(nx)]
    obj = obj + model.mayer(x0, xf, tp)
    g += model.events(x0, xf, tp)
    g = ca.vertcat(*[ca.SX(v) if isinstance(v, float) else v for v in g])
    assert g.shape[0] == len(spec["c_lo"]), (g.shape, len(spec["c_lo"]))
    return w, obj, g


def violation(gv, lo, hi, xv, xl, xh):
    v = 0.0
    for a, l, h in zip(gv, lo, hi):
        v = max(v, l - a, a - h)
    for a, l, h in zip(xv, xl, xh):
        v = max(v, l - a, a - h)
    return max(v, 0.0)


SOLVERS = ("sqp", "ipm")


def main():
    folder = sys.argv[1]
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    files = sorted(glob.glob(folder + "/*.json"))
    ours_all = {k: [] for k in SOLVERS}
    rel_diffs = {k: [] for k in SOLVERS}
    local = {k: [] for k in SOLVERS}
    ipopt_all = []
    warm_lines = []
    n_cold = 0
    ok = True
    for path in files:
        spec = json.load(open(path))
        w, obj, g = transcribe(spec)
        # Warm (MPC-like) specs start IPOPT from the same primal-dual point as ours, with
        # IPOPT's warm-start options set to our interior point's: push 1e-5 into the bounds,
        # barrier parameter 1e-4 (our mu_init_warm, the largest we start a warm solve at).
        warm = "lam_g0" in spec
        n_cold += 0 if warm else 1
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                "ipopt.tol": 1e-10, "ipopt.constr_viol_tol": 1e-9, "ipopt.max_iter": 3000}
        if warm:
            opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-4,
                         "ipopt.warm_start_bound_push": 1e-5, "ipopt.warm_start_bound_frac": 1e-5,
                         "ipopt.warm_start_slack_bound_push": 1e-5, "ipopt.warm_start_slack_bound_frac": 1e-5,
                         "ipopt.warm_start_mult_bound_push": 1e-5})
        # AGV_IPOPT_OPTS="mu_strategy=adaptive,mu_init=0.01" adds IPOPT options (experiments),
        # AGV_IPOPT_WARM_OPTS the same for the warm specs only.
        extra = os.environ.get("AGV_IPOPT_OPTS", "") + "," + (os.environ.get("AGV_IPOPT_WARM_OPTS", "") if warm else "")
        for kv in filter(None, extra.split(",")):
            k, v = kv.split("=")
            try:
                v = float(v) if "." in v or "e" in v else int(v)
            except ValueError:
                pass
            opts["ipopt." + k] = v
        solver = ca.nlpsol("s", "ipopt", {"x": w, "f": obj, "g": g}, opts)
        xl = [num(v) for v in spec["x_lo"]]
        xh = [num(v) for v in spec["x_hi"]]
        lo = [num(v) for v in spec["c_lo"]]
        hi = [num(v) for v in spec["c_hi"]]
        times = []
        sol = None
        for _ in range(repeats):
            t0 = time.perf_counter()
            if warm:
                sol = solver(x0=spec["x0"], lam_g0=spec["lam_g0"], lam_x0=spec["lam_x0"],
                             lbx=xl, ubx=xh, lbg=lo, ubg=hi)
            else:
                sol = solver(x0=spec["x0"], lbx=xl, ubx=xh, lbg=lo, ubg=hi)
            times.append((time.perf_counter() - t0) * 1e3)
        status = solver.stats()["return_status"]
        ip_iters = solver.stats()["iter_count"]
        f_ip = float(sol["f"])
        viol_ip = violation(np.array(sol["g"]).ravel(), lo, hi, np.array(sol["x"]).ravel(), xl, xh)
        med_ip = statistics.median(times)
        if not warm:
            ipopt_all += times
        fg = ca.Function("fg", [w], [obj, g])
        print(f"{spec['name']:28s} ipopt {status:18s} J={f_ip:.10e} viol={viol_ip:.1e} {med_ip:8.2f} ms {ip_iters} it")
        for key in SOLVERS:
            if key not in spec["ours"]:
                continue
            ours = spec["ours"][key]
            # Our solution evaluated with the CasADi functions too: an independent check of our NLP.
            f_o, g_o = fg(ours["x"])
            viol_o = violation(np.array(g_o).ravel(), lo, hi, ours["x"], xl, xh)
            f_ours = ours["objective"]
            rel = abs(f_ours - f_ip) / max(abs(f_ip), 1e-8)
            rel_eval = abs(float(f_o) - f_ours) / max(abs(f_ours), 1e-8)
            if warm:
                warm_lines.append(f"crosscheck-warm: problem={spec['name']} solver={key} it_ours={ours['iterations']} "
                                  f"it_ipopt={ip_iters} median_ms_ours={ours['median_ms']:.3f} "
                                  f"median_ms_ipopt={med_ip:.3f} speedup={med_ip / ours['median_ms']:.2f}")
            else:
                ours_all[key] += ours["times_ms"]
            good = rel <= 1e-6 and viol_o <= 1e-7 and viol_ip <= 1e-7 and rel_eval <= 1e-9
            note = "OK" if good else "MISMATCH"
            compared = rel
            if not good and viol_o <= 1e-7 and rel_eval <= 1e-9:
                # Different local optima from the same guess? Start IPOPT at our solution: if it
                # stays there, our point is a KKT point of the very same NLP, and the objectives
                # are compared there.
                popts = dict(opts)
                popts.update({"ipopt.bound_push": 1e-10, "ipopt.bound_frac": 1e-10, "ipopt.mu_init": 1e-7,
                              "ipopt.slack_bound_push": 1e-10, "ipopt.slack_bound_frac": 1e-10})
                polisher = ca.nlpsol("p", "ipopt", {"x": w, "f": obj, "g": g}, popts)
                pol = polisher(x0=ours["x"], lbx=xl, ubx=xh, lbg=lo, ubg=hi)
                rel_pol = abs(f_ours - float(pol["f"])) / max(abs(float(pol["f"])), 1e-8)
                note = f"MISMATCH (IPOPT from our point: J={float(pol['f']):.10e}, {polisher.stats()['return_status']})"
                if rel_pol <= 1e-6:
                    note = (f"LOCAL-OPTIMUM: IPOPT from our point agrees (rel {rel_pol:.1e}); "
                            f"ours is {'lower' if f_ours < f_ip else 'higher'} by {rel:.1e}")
                    local[key].append(f"{spec['name']} ({'lower' if f_ours < f_ip else 'higher'} by {rel:.1e})")
                    compared = rel_pol
                    good = True
            if not warm:
                rel_diffs[key].append(compared)
            ok = ok and good
            print(f"{'':28s} {key:5s} {ours['status']:18s} J={f_ours:.10e} viol={viol_o:.1e} "
                  f"{ours['median_ms']:8.2f} ms {ours['iterations']} it | rel_diff={rel:.1e} same_nlp={rel_eval:.0e} {note}")
    b = statistics.median(ipopt_all)
    for line in warm_lines:
        print(line)
    # One summary line per solver over the cold problems; the last one (the interior-point
    # method) is the headline.
    for key in SOLVERS:
        a = statistics.median(ours_all[key])
        if local[key]:
            print(f"{key}: other local optimum than IPOPT's from the same guess, objectives compared at "
                  f"our point: {', '.join(local[key])}")
        label = "crosscheck" if key == SOLVERS[-1] else f"crosscheck-{key}"
        print(f"{label}: problems={n_cold} max_rel_obj_diff={max(rel_diffs[key]):.2e} "
              f"median_ms_ours={a:.3f} median_ms_ipopt={b:.3f} speedup={b / a:.2f}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
