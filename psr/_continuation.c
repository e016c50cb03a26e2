/* Newton's method and grid continuation for the nine 3-PSR equations.
 *
 * Compiled at run time after the C that CasADi generates for the model's
 * `constraints_jacobian` Function (its Jacobian transposed, see psr/_compiled.py): the
 * equations come from the CasADi model, only the loop around them is written by hand.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NX 9

/* Work arrays of the generated function; sizes come from CasADi (macros set by Python). */
static casadi_int psr_iw[PSR_SZ_IW + 1];
static casadi_real psr_w[PSR_SZ_W + 1];

/* Counters for the benchmarks (psr_stats): Newton calls, failed calls, residual and
 * Jacobian evaluations, LU factorisations, Newton steps of the failed calls. */
static long psr_counts[6];

/* g = residual at x; A = its Jacobian, row-major (A[i * NX + c] = d g_i / d x_c): the
 * model's constraints_jacobian with the Jacobian transposed (psr_newton_system). */
static void residual_jacobian(const double *x, const double *h, const double *p, double *g, double *A) {
    const casadi_real *arg[PSR_SZ_ARG];
    casadi_real *res[PSR_SZ_RES];
    arg[0] = x; arg[1] = h; arg[2] = p;
    res[0] = g; res[1] = A;
    psr_newton_system(arg, res, psr_iw, psr_w, 0);
    psr_counts[2]++;
}

/* LU factorisation with partial pivoting of a row-major N x N matrix A, in place: row
 * perm[k] of A holds row k of the factors (unit lower factor left of the diagonal, U from
 * it on), inv[k] the reciprocal of U's diagonal. Returns the sign of det(A), 0 where A
 * is singular. The pivot is that of plain Gaussian elimination with partial pivoting
 * (the largest magnitude in the column, the first of equals). Rows are exchanged by
 * index, the pivot search is branch-free and every loop has a fixed trip count once
 * unrolled: a third of the time of the textbook loop. solve: A x = b, b becomes x,
 * column by column (the updates of one column are independent of one another). */
#define PSR_DENSE_LU(NAME, N)                                                              \
    static int NAME(double *A, int *perm, double *inv) {                                   \
        double *row[N];                                                                    \
        int sign = 1;                                                                      \
        for (int i = 0; i < N; i++) { row[i] = A + i * N; perm[i] = i; }                   \
        _Pragma("GCC unroll 9") for (int k = 0; k < N; k++) {                              \
            int piv = k;                                                                   \
            double best = fabs(row[k][k]);                                                 \
            _Pragma("GCC unroll 9") for (int i = k + 1; i < N; i++) {                      \
                double v = fabs(row[i][k]);                                                \
                int better = v > best;                                                     \
                best = better ? v : best;                                                  \
                piv = better ? i : piv;                                                    \
            }                                                                              \
            if (!(best > 1e-300)) return 0;                                                \
            double *t = row[k]; row[k] = row[piv]; row[piv] = t;                           \
            int ti = perm[k]; perm[k] = perm[piv]; perm[piv] = ti;                         \
            sign = piv != k ? -sign : sign;                                                \
            const double *rk = row[k];                                                     \
            double d = rk[k];                                                              \
            sign = d < 0 ? -sign : sign;                                                   \
            double r = 1.0 / d;                                                            \
            inv[k] = r;                                                                    \
            _Pragma("GCC unroll 9") for (int i = k + 1; i < N; i++) {                      \
                double *ri = row[i];                                                       \
                double f = ri[k] * r;                                                      \
                ri[k] = f;                                                                 \
                _Pragma("GCC unroll 9") for (int c = k + 1; c < N; c++) ri[c] -= f * rk[c]; \
            }                                                                              \
        }                                                                                  \
        return sign;                                                                       \
    }                                                                                      \
    static void NAME##_solve(const double *A, const int *perm, const double *inv, double *b) { \
        double y[N];                                                                       \
        _Pragma("GCC unroll 9") for (int k = 0; k < N; k++) y[k] = b[perm[k]];             \
        _Pragma("GCC unroll 9") for (int c = 0; c < N - 1; c++) {                          \
            double v = y[c];                                                               \
            _Pragma("GCC unroll 9") for (int i = c + 1; i < N; i++) y[i] -= A[perm[i] * N + c] * v; \
        }                                                                                  \
        _Pragma("GCC unroll 9") for (int c = N - 1; c >= 0; c--) {                         \
            double v = y[c] * inv[c];                                                      \
            y[c] = v;                                                                      \
            _Pragma("GCC unroll 9") for (int i = 0; i < c; i++) y[i] -= A[perm[i] * N + c] * v; \
        }                                                                                  \
        memcpy(b, y, sizeof(y));                                                           \
    }

#ifdef PSR_ARM_BLOCKS
PSR_DENSE_LU(lu6, 6)
#else
PSR_DENSE_LU(lu9, NX)
#endif

/* The factors of the Newton matrix J (row-major). Where CasADi's Jacobian has the
 * sparsity psr/_compiled.py checks for (PSR_ARM_BLOCKS: arm equation i, rows 0-2,
 * touches corner i, columns 3i..3i+2, only), each arm row is eliminated first with its
 * largest entry as pivot (at least |a_i| / sqrt(3) = l / sqrt(3) in magnitude: never
 * small), which touches the other six rows and no other arm row; what remains is a
 * dense 6 x 6 system in the six other unknowns, factorised with partial pivoting: about
 * a third of the work of the 9 x 9 LU. Otherwise the 9 x 9 LU. */
typedef struct {
    double M[NX * NX];   /* the 9 x 9 factors, or the 6 x 6 ones (first 36) */
    int perm[NX];
    double inv[NX];
#ifdef PSR_ARM_BLOCKS
    double arm[3][3];    /* arm row k within its corner's columns, pivot first */
    double arm_inv[3];   /* reciprocals of the pivots */
    double mult[6][3];   /* multipliers of the arm rows in rows 3..8 */
    int pivot[3];        /* which column of its corner arm row k pivots on (0..2) */
#endif
} psr_factors;

/* Factorise J (row-major, not modified); returns the sign of det(J), 0 where singular. */
static int factor(const double *J, psr_factors *f) {
    psr_counts[3]++;
#ifdef PSR_ARM_BLOCKS
    double W[6][NX];
    memcpy(W, J + 3 * NX, sizeof(W));
    int sign = 1;
    for (int k = 0; k < 3; k++) {
        const double *r = J + k * NX + 3 * k;
        double v0 = fabs(r[0]), v1 = fabs(r[1]), v2 = fabs(r[2]);
        int t = v1 > v0 ? 1 : 0;
        double best = v1 > v0 ? v1 : v0;
        t = v2 > best ? 2 : t;
        best = v2 > best ? v2 : best;
        if (!(best > 1e-300)) return 0;
        f->pivot[k] = t;
        /* the pivot's column to the front of its corner's columns (a swap where t > 0) */
        int o1 = t == 1 ? 0 : 1, o2 = t == 2 ? 0 : 2;
        double a0 = r[t], a1 = r[o1], a2 = r[o2];
        f->arm[k][0] = a0; f->arm[k][1] = a1; f->arm[k][2] = a2;
        sign = (a0 < 0) != (t != 0) ? -sign : sign;
        double ip = 1.0 / a0;
        f->arm_inv[k] = ip;
        for (int i = 0; i < 6; i++) {
            double *w = W[i] + 3 * k;
            double w0 = w[t], w1 = w[o1], w2 = w[o2];
            double m = w0 * ip;
            f->mult[i][k] = m;
            w[0] = 0.0;
            w[1] = w1 - m * a1;
            w[2] = w2 - m * a2;
        }
    }
    /* columns then in the order (pivots 0, 3, 6, then 1, 2, 4, 5, 7, 8): an even
     * permutation (six inversions), the sign stays */
    static const int rest[6] = {1, 2, 4, 5, 7, 8};
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) f->M[i * 6 + j] = W[i][rest[j]];
    int s6 = lu6(f->M, f->perm, f->inv);
    return s6 == 0 ? 0 : sign * s6;
#else
    memcpy(f->M, J, sizeof(f->M));
    return lu9(f->M, f->perm, f->inv);
#endif
}

/* Solve J x = b with the factors of J; b becomes x. */
static void factor_solve(const psr_factors *f, double *b) {
#ifdef PSR_ARM_BLOCKS
    double y[6], x[NX];
    for (int i = 0; i < 6; i++) y[i] = b[3 + i] - f->mult[i][0] * b[0] - f->mult[i][1] * b[1] - f->mult[i][2] * b[2];
    lu6_solve(f->M, f->perm, f->inv, y);
    for (int k = 0; k < 3; k++) {
        double x1 = y[2 * k], x2 = y[2 * k + 1];
        double x0 = (b[k] - f->arm[k][1] * x1 - f->arm[k][2] * x2) * f->arm_inv[k];
        /* back to the corner's own column order */
        int t = f->pivot[k];
        double *o = x + 3 * k;
        o[0] = t == 0 ? x0 : t == 1 ? x1 : x2;
        o[1] = t == 1 ? x0 : x1;
        o[2] = t == 2 ? x0 : x2;
    }
    memcpy(b, x, sizeof(x));
#else
    lu9_solve(f->M, f->perm, f->inv, b);
#endif
}

static double max_abs(const double *g) {
    double worst = 0.0;
    for (int i = 0; i < NX; i++) {
        double a = fabs(g[i]);
        if (!(a <= worst)) worst = a; /* NaN propagates as "not converged" */
    }
    return worst;
}

/* Newton from x (overwritten). Returns 1 when max|residual| <= tol, else 0.
 * *iters: steps taken; *detsign: sign of det(Jacobian) at the last linearisation.
 * give_up > 0 (the grid continuation): stop early where the residual has not fallen
 * below give_up times its first value after 4 steps; a converging Newton step there
 * has long since squared it. */
static int newton_opt(double *x, const double *h, const double *p, double tol, int maxit, double give_up,
                      int *iters, int *detsign) {
    double g[NX], A[NX * NX];
    psr_factors f;
    double first = 0.0;
    *iters = 0;
    *detsign = 0;
    psr_counts[0]++;
    for (int k = 0;; k++) {
        residual_jacobian(x, h, p, g, A);
        double worst = max_abs(g);
        if (worst <= tol) {
            if (k == 0) *detsign = factor(A, &f);
            return 1;
        }
        if (k == 0) first = worst;
        if (k == maxit || isnan(worst) || (give_up > 0 && k >= 4 && !(worst <= give_up * first))) {
            psr_counts[1]++;
            psr_counts[5] += k;
            return 0;
        }
        int s = factor(A, &f);
        if (s == 0) { psr_counts[1]++; psr_counts[5] += k; return 0; }
        *detsign = s;
        factor_solve(&f, g);
        for (int i = 0; i < NX; i++) x[i] -= g[i];
        *iters = k + 1;
    }
}

static int newton(double *x, const double *h, const double *p, double tol, int maxit, int *iters, int *detsign) {
    return newton_opt(x, h, p, tol, maxit, 0.0, iters, detsign);
}

/* Copy the counters into out[6] and reset them. */
void psr_stats(long long *out) {
    for (int k = 0; k < 6; k++) out[k] = psr_counts[k];
    memset(psr_counts, 0, sizeof(psr_counts));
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

/* A series of heights H (n x 3) followed from tick start - 1 (its corners in X): each tick
 * from the previous tick's corners lifted by the rise of the sliders' mean (the guess of
 * forward.follow), kept where Newton converges with det(J) of sign `sign` and the corners
 * moved less than `jump` from the guess. Stops at the first tick that is not kept (its
 * X row is left as Newton left it) and returns its index, or n when every tick is kept.
 * The same Newton, guess and acceptance as follow's loop over solve_points, one call per
 * block of ticks instead of one per tick. */
long psr_follow(const double *p, long start, long n, const double *H, double *X, double tol, int maxit, int sign,
                double jump) {
    for (long k = start; k < n; k++) {
        const double *hp = H + 3 * (k - 1), *hk = H + 3 * k;
        double rise = ((hk[0] + hk[1]) + hk[2]) / 3.0 - ((hp[0] + hp[1]) + hp[2]) / 3.0; /* numpy's mean of 3 */
        double *x = X + NX * k, guess[NX];
        for (int i = 0; i < NX; i++) guess[i] = X[NX * (k - 1) + i] + (i % 3 == 2 ? rise : 0.0);
        memcpy(x, guess, sizeof(guess));
        int it, ds;
        if (!newton(x, hk, p, tol, maxit, &it, &ds) || ds != sign) return k;
        double worst = 0.0;
        for (int i = 0; i < NX; i++) {
            double d = fabs(x[i] - guess[i]);
            if (!(d <= worst)) worst = d;
        }
        if (!(worst < jump)) return k;
    }
    return n;
}

/* The grid continuation gives up on a Newton call whose residual has not halved in 4
 * steps. Such calls are points off the branch (the mechanism cannot be assembled
 * there); they used to run all MAX_ITERATIONS steps, a fifth of the continuation's
 * time. Over the default study (1,608 designs with a home pose, 200 x 200 grids) the
 * solved sets are unchanged; a few points are solved from another neighbour instead,
 * their corners within 4e-10 r of before. */
#define GIVE_UP 0.5

/* Continuation over the grid h2[i] x h3[j] (slider 1 at h1), breadth first from the seed
 * (i0, j0) whose guess is x0. A point is solved from an already solved 4-neighbour (its
 * parent), with a linear predictor where the point beyond the parent is solved too. The
 * solution is kept only where Newton converges, the corners moved at most max_step from
 * the parent's, and det(J) has the seed's sign: a change of sign means the path crossed a
 * singularity, i.e. left the physical branch.
 * Outputs: X (n2*n3 x 9, NaN where not solved), solved (0/1), iters. Returns the number of solved points,
 * -1 where the seed fails, -2 when out of memory. */
long psr_solve_grid(const double *p, double h1, const double *h2, long n2, const double *h3, long n3,
                    long i0, long j0, const double *x0, double tol, int maxit, double max_step,
                    double *X, signed char *solved, int *iters) {
    long npts = n2 * n3;
    long cap = 4 * npts + 1;
    /* (point, parent) pairs as 32-bit indices: half the memory traffic of longs */
    if (npts > 2147483647L) return -2;
    int *queue = (int *)malloc(sizeof(int) * 2 * (size_t)cap);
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
            queue[2 * tail] = (int)nb;
            queue[2 * tail + 1] = (int)cur;
            tail++;
        }
        int done = 0;
        while (!done) {
            if (head == tail) {
                free(queue);
                for (long k = 0; k < npts; k++)
                    if (!solved[k])
                        for (int c = 0; c < NX; c++) X[NX * k + c] = NAN;
                return count;
            }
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
            if (!newton_opt(x, h, p, tol, maxit, GIVE_UP, &it, &ds) || ds != seedsign) continue;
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

/* The exact inverse along a series (psr.inverse's series path): Newton on the twelve
 * equations of the model's inverse_equations (Eqs. 1-3, roll, pitch and the centre's
 * height at their targets), with its Jacobian transposed (psr_inverse_system: row by
 * row, as the LU reads it). The same steps, tolerances and guess as the Python loop of
 * _SeriesPath.series, one call per run of samples instead of two CasADi calls a step. */
static casadi_int psr_inv_iw[PSR_INV_SZ_IW + 1];
static casadi_real psr_inv_w[PSR_INV_SZ_W + 1];

PSR_DENSE_LU(lu12, 12)

static double max_abs12(const double *g) {
    double worst = 0.0;
    for (int i = 0; i < 12; i++) {
        double a = fabs(g[i]);
        if (!(a <= worst)) worst = a; /* NaN propagates: never converged */
    }
    return worst;
}

/* _PoseProblem.newton: at most maxit steps, done where max|residual| < 1e-13 before a
 * step; after maxit steps converged where it is < 1e-11. v (12) is overwritten. */
static int inverse_newton(double *v, const double *target, const double *p, int maxit) {
    double g[12], A[144], inv[12];
    int perm[12];
    const casadi_real *arg[PSR_INV_SZ_ARG];
    casadi_real *res[PSR_INV_SZ_RES];
    arg[0] = v; arg[1] = target; arg[2] = p;
    res[0] = g; res[1] = A;
    for (int it = 0; it < maxit; it++) {
        psr_inverse_system(arg, res, psr_inv_iw, psr_inv_w, 0);
        if (max_abs12(g) < 1e-13) return 1;
        if (lu12(A, perm, inv) == 0) return 0; /* singular: numpy's LinAlgError */
        lu12_solve(A, perm, inv, g);
        for (int i = 0; i < 12; i++) v[i] -= g[i];
    }
    psr_inverse_system(arg, res, psr_inv_iw, psr_inv_w, 0);
    return max_abs12(g) < 1e-11;
}

/* Samples start..n-1 of targets T (n x 3: roll deg, pitch deg, centre height r), each
 * from the previous sample's unknowns V (n x 12: corners, heights) lifted rigidly by the
 * rise of the target height. Stops at the first sample with a target that is not finite
 * or where Newton does not converge (its V row is left as Newton left it) and returns
 * its index, or n when every sample is solved. */
long psr_inverse_series(const double *p, long start, long n, const double *T, double *V, int maxit) {
    for (long k = start; k < n; k++) {
        const double *t = T + 3 * k;
        if (!(isfinite(t[0]) && isfinite(t[1]) && isfinite(t[2]))) return k;
        double rise = t[2] - T[3 * (k - 1) + 2];
        const double *w = V + 12 * (k - 1);
        double *v = V + 12 * k;
        for (int i = 0; i < 9; i++) v[i] = w[i] + (i % 3 == 2 ? rise : 0.0);
        for (int i = 9; i < 12; i++) v[i] = w[i] + rise;
        if (!inverse_newton(v, t, p, maxit)) return k;
    }
    return n;
}
