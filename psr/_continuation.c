/* Newton's method and grid continuation for the nine 3-PSR equations.
 *
 * Compiled at run time after the C that CasADi generates for the model's
 * `constraints_jacobian` Function (see psr/_compiled.py): the equations come from
 * the CasADi model, only the loop around them is written by hand.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NX 9

/* Work arrays of the generated function; sizes come from CasADi (macros set by Python). */
static casadi_int psr_iw[PSR_SZ_IW + 1];
static casadi_real psr_w[PSR_SZ_W + 1];

static void residual_jacobian(const double *x, const double *h, const double *p, double *g, double *J) {
    const casadi_real *arg[PSR_SZ_ARG];
    casadi_real *res[PSR_SZ_RES];
    arg[0] = x; arg[1] = h; arg[2] = p;
    res[0] = g; res[1] = J;
    constraints_jacobian(arg, res, psr_iw, psr_w, 0);
}

/* Solve J dx = g in place (g becomes dx); J is column-major and is overwritten.
 * Returns the sign of det(J), 0 where J is singular. Gaussian elimination with
 * partial pivoting. */
static int solve9(double *J, double *g) {
    int sign = 1;
    for (int k = 0; k < NX; k++) {
        int piv = k;
        double best = fabs(J[k + NX * k]);
        for (int i = k + 1; i < NX; i++) {
            double v = fabs(J[i + NX * k]);
            if (v > best) { best = v; piv = i; }
        }
        if (!(best > 1e-300)) return 0;
        if (piv != k) {
            for (int c = 0; c < NX; c++) {
                double t = J[k + NX * c]; J[k + NX * c] = J[piv + NX * c]; J[piv + NX * c] = t;
            }
            double t = g[k]; g[k] = g[piv]; g[piv] = t;
            sign = -sign;
        }
        double d = J[k + NX * k];
        if (d < 0) sign = -sign;
        for (int i = k + 1; i < NX; i++) {
            double f = J[i + NX * k] / d;
            if (f == 0.0) continue;
            for (int c = k + 1; c < NX; c++) J[i + NX * c] -= f * J[k + NX * c];
            g[i] -= f * g[k];
        }
    }
    for (int k = NX - 1; k >= 0; k--) {
        double s = g[k];
        for (int c = k + 1; c < NX; c++) s -= J[k + NX * c] * g[c];
        g[k] = s / J[k + NX * k];
    }
    return sign;
}

/* Newton from x (overwritten). Returns 1 when max|residual| <= tol, else 0.
 * *iters: steps taken; *detsign: sign of det(Jacobian) at the last linearisation. */
static int newton(double *x, const double *h, const double *p, double tol, int maxit,
                  int *iters, int *detsign) {
    double g[NX], J[NX * NX];
    *iters = 0;
    *detsign = 0;
    for (int k = 0;; k++) {
        residual_jacobian(x, h, p, g, J);
        double worst = 0.0;
        for (int i = 0; i < NX; i++) {
            double a = fabs(g[i]);
            if (!(a <= worst)) worst = a; /* NaN propagates as "not converged" */
        }
        if (worst <= tol) {
            if (k == 0) *detsign = solve9(J, g);
            return 1;
        }
        if (k == maxit || isnan(worst)) return 0;
        int s = solve9(J, g);
        if (s == 0) return 0;
        *detsign = s;
        for (int i = 0; i < NX; i++) x[i] -= g[i];
        *iters = k + 1;
    }
}

/* Independent points: heights H (n x 3), guesses X (n x 9, overwritten by the solutions). */
int psr_solve_points(const double *p, long n, const double *H, double *X, double tol, int maxit,
                     signed char *converged, int *iters, signed char *detsign) {
    for (long k = 0; k < n; k++) {
        int it, ds;
        converged[k] = (signed char)newton(X + NX * k, H + 3 * k, p, tol, maxit, &it, &ds);
        iters[k] = it;
        detsign[k] = (signed char)ds;
    }
    return 0;
}

/* Continuation over the grid h2[i] x h3[j] (slider 1 at h1), breadth first from the seed
 * (i0, j0) whose guess is x0. A point is solved from an already solved 4-neighbour (its
 * parent), with a linear predictor where the point beyond the parent is solved too. The
 * solution is kept only where Newton converges, the corners moved at most max_step from
 * the parent's, and det(J) has the seed's sign: a change of sign means the path crossed a
 * singularity, i.e. left the physical branch.
 * Outputs: X (n2*n3 x 9), solved (0/1), iters. Returns the number of solved points,
 * -1 where the seed fails, -2 when out of memory. */
long psr_solve_grid(const double *p, double h1, const double *h2, long n2, const double *h3, long n3,
                    long i0, long j0, const double *x0, double tol, int maxit, double max_step,
                    double *X, signed char *solved, int *iters) {
    long npts = n2 * n3;
    long cap = 4 * npts + 1;
    long *queue = (long *)malloc(sizeof(long) * 2 * cap);
    if (!queue) return -2;
    memset(solved, 0, (size_t)npts);
    for (long k = 0; k < npts; k++) iters[k] = 0;

    long seed = i0 * n3 + j0;
    double h[3] = {h1, h2[i0], h3[j0]};
    int it, seedsign;
    memcpy(X + NX * seed, x0, sizeof(double) * NX);
    if (!newton(X + NX * seed, h, p, tol, maxit, &it, &seedsign) || seedsign == 0) {
        free(queue);
        return -1;
    }
    solved[seed] = 1;
    iters[seed] = it;
    long count = 1, head = 0, tail = 0;
    static const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    long cur = seed;
    double x[NX];
    for (;;) {
        long ci = cur / n3, cj = cur % n3;
        for (int m = 0; m < 4; m++) {
            long ni = ci + di[m], nj = cj + dj[m];
            if (ni < 0 || ni >= n2 || nj < 0 || nj >= n3) continue;
            long nb = ni * n3 + nj;
            if (solved[nb] || tail >= cap) continue;
            queue[2 * tail] = nb;
            queue[2 * tail + 1] = cur;
            tail++;
        }
        int done = 0;
        while (!done) {
            if (head == tail) { free(queue); return count; }
            long pt = queue[2 * head], parent = queue[2 * head + 1];
            head++;
            if (solved[pt]) continue;
            long pi = parent / n3, pj = parent % n3, qi = 2 * pi - pt / n3, qj = 2 * pj - pt % n3;
            const double *xp = X + NX * parent;
            int predict = qi >= 0 && qi < n2 && qj >= 0 && qj < n3 && solved[qi * n3 + qj];
            const double *xq = predict ? X + NX * (qi * n3 + qj) : xp;
            for (int k = 0; k < NX; k++) x[k] = 2.0 * xp[k] - xq[k];
            h[1] = h2[pt / n3];
            h[2] = h3[pt % n3];
            int ds;
            if (!newton(x, h, p, tol, maxit, &it, &ds) || ds != seedsign) continue;
            double moved = 0.0;
            for (int k = 0; k < NX; k++) {
                double a = fabs(x[k] - xp[k]);
                if (a > moved) moved = a;
            }
            if (!(moved <= max_step)) continue;
            memcpy(X + NX * pt, x, sizeof(double) * NX);
            solved[pt] = 1;
            iters[pt] = it;
            count++;
            cur = pt;
            done = 1;
        }
    }
}
