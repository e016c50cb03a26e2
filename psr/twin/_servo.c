/* The twin's tick in C (psr/twin/servo.py builds it; psr/twin/simulate.py's _servo is the
 * same step in Python, and the two agree bit for bit: tests/test_twin.py).
 *
 * Each integrator step: each slider's force limit from the motor's pull-out curve at its
 * current speed (numpy.interp's formula, its NaN fallback included), the servo aimed at
 * the tick's linear command with velocity feed-forward, mj_step, and the belt's force
 * summed into the half tick it falls in. Only plain IEEE operations in the order numpy
 * does them: no reassociation (no -ffast-math) and no fused multiply-add
 * (-ffp-contract=off), or the numbers would drift from the Python loop's.
 *
 * mj_step comes as a pointer, from the libmujoco the mujoco module loaded: one MuJoCo in
 * the process, the model and data its bindings made. */
#include <math.h>
#include <setjmp.h>
#include <string.h>
#include <mujoco/mjdata.h>
#include <mujoco/mjmodel.h>

typedef void (*psr_mj_fn)(const mjModel *m, mjData *d);

/* numpy.interp(x, xp, fp, right=right) at one x >= 0 (numpy's compiled_base.c). */
static double psr_interp(double x, const double *xp, const double *fp, long n, double right) {
    if (n == 1) return x > xp[0] ? right : fp[0];
    if (x > xp[n - 1]) return right;
    if (x < xp[0]) return fp[0];
    if (x == xp[n - 1]) return fp[n - 1];
    long lo = 0, hi = n - 1; /* xp[lo] <= x < xp[hi] */
    while (hi - lo > 1) {
        long mid = (lo + hi) / 2;
        if (x >= xp[mid]) lo = mid; else hi = mid;
    }
    if (xp[lo] == x) return fp[lo];
    double slope = (fp[lo + 1] - fp[lo]) / (xp[lo + 1] - xp[lo]);
    double y = slope * (x - xp[lo]) + fp[lo];
    if (isnan(y)) {
        y = slope * (x - xp[lo + 1]) + fp[lo + 1];
        if (isnan(y) && fp[lo] == fp[lo + 1]) y = fp[lo];
    }
    return y;
}

/* MuJoCo's errors (mju_error: its default prints and exits the process) come back here
 * while the loop runs, as the bindings turn them into mujoco.FatalError. One run at a
 * time per process: the twin is single-threaded. */
static jmp_buf psr_twin_jump;
static char psr_twin_message[512];

static void psr_twin_on_error(const char *message) {
    strncpy(psr_twin_message, message, sizeof psr_twin_message - 1);
    psr_twin_message[sizeof psr_twin_message - 1] = 0;
    longjmp(psr_twin_jump, 1);
}

/* Ticks k0 .. k1 - 1 of a run, tick k from commanded[k - 1] to commanded[k] (rows of 3,
 * metres) in `substeps` integrator steps; the belt force of steps j < half summed into
 * total[k - 1], the rest into total[k]. After each tick, with heights non-NULL, the
 * tick's record as simulate.run_positions makes it (mj_kinematics, then the sliders'
 * positions and accelerations and the corner sites' positions into row k of heights,
 * accel, corners). Stops after the first tick in which the model touched anything:
 * returns that tick + 1 with its distinct contact geom pairs in pairs[2 * p],
 * pairs[2 * p + 1] (npairs[0] of them, at most cap), else returns k1. On a MuJoCo error
 * returns -1 with its message in message (message_len bytes); user_error is libmujoco's
 * mju_user_error, restored on every return. */
long psr_twin_ticks(void *step_fn, void *kinematics_fn, const mjModel *m, mjData *d, long k0, long k1,
                    long substeps, long half, const double *commanded, double tick_hz, double lead,
                    double efficiency, const long *qadr, const long *dofs, const long *sites, const double *armature,
                    const double *curve_speed, const double *curve_force, long ncurve, double *total,
                    double *heights, double *accel, double *corners, int *pairs, long cap, long *npairs,
                    void (**user_error)(const char *), char *message, long message_len) {
    psr_mj_fn step = (psr_mj_fn)step_fn, kinematics = (psr_mj_fn)kinematics_fn;
    void (*saved)(const char *) = *user_error;
    *user_error = psr_twin_on_error;
    if (setjmp(psr_twin_jump)) {
        *user_error = saved;
        strncpy(message, psr_twin_message, message_len - 1);
        message[message_len - 1] = 0;
        return -1;
    }
    double *forcerange = m->actuator_forcerange;
    npairs[0] = 0;
    for (long k = k0; k < k1; k++) {
        const double *a = commanded + 3 * (k - 1), *b = commanded + 3 * k;
        double speed[3], diff[3];
        for (int i = 0; i < 3; i++) {
            diff[i] = b[i] - a[i];
            speed[i] = diff[i] * tick_hz;
        }
        for (long j = 0; j < substeps; j++) {
            double frac = (double)j / (double)substeps;
            for (int i = 0; i < 3; i++) {
                double limit = psr_interp(fabs(d->qvel[dofs[i]]), curve_speed, curve_force, ncurve, 0.0);
                forcerange[2 * i] = -limit;
                forcerange[2 * i + 1] = limit;
                double target = a[i] + frac * diff[i];
                d->ctrl[i] = efficiency * (target + lead * speed[i]);
            }
            step(m, d);
            double *row = total + 3 * (j < half ? k - 1 : k);
            for (int i = 0; i < 3; i++) row[i] += d->qfrc_actuator[dofs[i]] - armature[i] * d->qacc[dofs[i]];
            for (int c = 0; c < d->ncon; c++) {
                int g1 = d->contact[c].geom[0], g2 = d->contact[c].geom[1];
                if (g1 > g2) { int t = g1; g1 = g2; g2 = t; }
                long p = 0;
                while (p < npairs[0] && (pairs[2 * p] != g1 || pairs[2 * p + 1] != g2)) p++;
                if (p == npairs[0] && p < cap) {
                    pairs[2 * p] = g1;
                    pairs[2 * p + 1] = g2;
                    npairs[0]++;
                }
            }
        }
        if (heights) {
            kinematics(m, d); /* mj_step leaves the positions of the state before its step */
            for (int i = 0; i < 3; i++) {
                heights[3 * k + i] = d->qpos[qadr[i]];
                accel[3 * k + i] = d->qacc[dofs[i]];
                for (int c = 0; c < 3; c++) corners[9 * k + 3 * i + c] = d->site_xpos[3 * sites[i] + c];
            }
        }
        if (npairs[0]) {
            *user_error = saved;
            return k + 1;
        }
    }
    *user_error = saved;
    return k1;
}
