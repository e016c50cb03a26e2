/* Exact workspace areas: the images of the slider-grid cells in the roll-pitch plane.
 *
 * Compiled with _continuation.c (psr/_compiled.py); psr/workspace.py calls it and keeps
 * shapely for everything else (and as the reference the tests compare it with).
 *
 * The workspace is the union of the cell images: convex quadrilaterals where the map is
 * regular, two triangles (p0, p1, p2), (p0, p2, p3) where a cell is folded or twisted.
 * Every valid cell is united exactly by the boundary formula
 *
 *     area(U) = 1/2 * sum over the boundary of U of (x dy - y dx),
 *
 * the boundary of U being the parts of the polygons' edges inside no other polygon:
 * each edge is clipped against the interiors of the polygons near it, and an edge that
 * two polygons share with the same direction (a fold line: the cells on both sides
 * cover the same side of it) counts once. Neighbouring cells share their corners bit
 * for bit, so those coincidences are found exactly. Inside a polygon Q (the scoring
 * polygon), the boundary of U n Q is the boundary of U inside Q plus the boundary of Q
 * inside U. Edges two neighbours share in opposite directions cancel and are skipped,
 * so the work follows the outline of U and its folds, not its cells.
 */

/* The valid part of a triangle clipped by K <= PSR_MAXK constraint margins (the
 * boundary area, below) gains at most one vertex per margin: at most PSR_MAXV - 1. It
 * enters the union as a fan of PSR_CHUNKS convex quadrilaterals at most, so that every
 * polygon there keeps a cell's 3 or 4 vertices (a smaller record: the union runs faster). */
#define PSR_MAXK 12
#define PSR_MAXV 16
#define PSR_CHUNKS 7

typedef struct {
    int n;            /* 3 or 4 vertices, counter-clockwise, convex */
    double x[4], y[4];
    double x0, y0, x1, y1; /* bounding box */
} psr_poly;

static void poly_box(psr_poly *p) {
    p->x0 = p->x1 = p->x[0];
    p->y0 = p->y1 = p->y[0];
    for (int k = 1; k < p->n; k++) {
        if (p->x[k] < p->x0) p->x0 = p->x[k];
        if (p->x[k] > p->x1) p->x1 = p->x[k];
        if (p->y[k] < p->y0) p->y0 = p->y[k];
        if (p->y[k] > p->y1) p->y1 = p->y[k];
    }
}

static double cross2(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

/* The part (t0, t1) of the segment a + t d, t in [0, 1], strictly inside the convex
 * counter-clockwise polygon p; returns 0 where empty. */
static int clip_convex(const psr_poly *p, double ax, double ay, double dx, double dy, double *t0, double *t1) {
    double lo = 0.0, hi = 1.0;
    for (int k = 0; k < p->n; k++) {
        int m = k + 1 == p->n ? 0 : k + 1;
        double ex = p->x[m] - p->x[k], ey = p->y[m] - p->y[k];
        double f0 = cross2(ex, ey, ax - p->x[k], ay - p->y[k]);
        double f1 = cross2(ex, ey, dx, dy);
        if (f1 == 0.0) {
            if (!(f0 > 0.0)) return 0;
        } else {
            double t = -f0 / f1;
            if (f1 > 0.0) { if (t > lo) lo = t; }
            else if (t < hi) hi = t;
        }
        if (!(lo < hi)) return 0;
    }
    *t0 = lo;
    *t1 = hi;
    return 1;
}

/* The scoring polygon: vertices counter-clockwise, any simple polygon. */
typedef struct {
    long n;
    const double *x, *y;
    double x0, y0, x1, y1;
} psr_region;

/* Parameters t at which the line a + t d crosses the boundary of q, sorted; returns
 * their number. Inside q is where an odd number of them lie below t. */
static int region_crossings(const psr_region *q, double ax, double ay, double dx, double dy, double *ts) {
    int m = 0;
    for (long k = 0; k < q->n; k++) {
        long j = k + 1 == q->n ? 0 : k + 1;
        double sa = cross2(dx, dy, q->x[k] - ax, q->y[k] - ay);
        double sb = cross2(dx, dy, q->x[j] - ax, q->y[j] - ay);
        if ((sa > 0.0) != (sb > 0.0)) {
            double ex = q->x[j] - q->x[k], ey = q->y[j] - q->y[k];
            double den = cross2(dx, dy, ex, ey);
            if (den == 0.0) continue;
            double t = cross2(q->x[k] - ax, q->y[k] - ay, ex, ey) / den;
            int i = m++;
            while (i > 0 && ts[i - 1] > t) { ts[i] = ts[i - 1]; i--; }
            ts[i] = t;
        }
    }
    return m;
}

/* Boundary integral of the segment from a + u0 d to a + u1 d (origin ox, oy). */
static double piece(double ax, double ay, double dx, double dy, double u0, double u1, double ox, double oy) {
    double px = ax + u0 * dx - ox, py = ay + u0 * dy - oy;
    double qx = ax + u1 * dx - ox, qy = ay + u1 * dy - oy;
    return 0.5 * cross2(px, py, qx, qy);
}

/* The same for the parts of [u0, u1] inside q, given its crossings ts[0..m). */
static double piece_in(double ax, double ay, double dx, double dy, double u0, double u1, const double *ts, int m,
                       double ox, double oy) {
    double total = 0.0;
    int below = 0;
    while (below < m && ts[below] <= u0) below++;
    double s = u0;
    int inside = below & 1;
    for (int k = below; k <= m; k++) {
        double e = k < m && ts[k] < u1 ? ts[k] : u1;
        if (inside && e > s) total += piece(ax, ay, dx, dy, s, e, ox, oy);
        if (e >= u1) break;
        s = e;
        inside = !inside;
    }
    return total;
}

/* Uniform grid of bins over the polygons' bounding boxes, for neighbour queries. */
typedef struct {
    long nb;                 /* bins per side */
    double x0, y0, sx, sy;   /* origin and bin size */
    long *start, *items;     /* CSR: polygons of bin b are items[start[b] .. start[b + 1]) */
} psr_bins;

static long bin_of(double v, double v0, double s, long nb) {
    double f = (v - v0) / s;
    if (!(f > 0.0)) return 0;
    long b = (long)f;
    return b >= nb ? nb - 1 : b;
}

static int bins_build(psr_bins *g, const psr_poly *p, long np) {
    double x0 = p[0].x0, y0 = p[0].y0, x1 = p[0].x1, y1 = p[0].y1;
    for (long i = 1; i < np; i++) {
        if (p[i].x0 < x0) x0 = p[i].x0;
        if (p[i].y0 < y0) y0 = p[i].y0;
        if (p[i].x1 > x1) x1 = p[i].x1;
        if (p[i].y1 > y1) y1 = p[i].y1;
    }
    /* bins about the size of a polygon: a query then meets its neighbours only */
    double size = 0.0;
    for (long i = 0; i < np; i++) size += (p[i].x1 - p[i].x0) + (p[i].y1 - p[i].y0);
    size = size / (2.0 * np) + 1e-300;
    double span = x1 - x0 > y1 - y0 ? x1 - x0 : y1 - y0;
    double want = span / size + 1.0;
    long nb = want < 1.0 ? 1 : want > 2048.0 ? 2048 : (long)want;
    if (nb * nb > 16 * np + 64) nb = (long)sqrt(16.0 * np + 64.0);
    g->nb = nb;
    g->x0 = x0;
    g->y0 = y0;
    g->sx = (x1 - x0) / nb + 1e-300;
    g->sy = (y1 - y0) / nb + 1e-300;
    g->start = (long *)calloc((size_t)(nb * nb + 1), sizeof(long));
    if (!g->start) return 0;
    long total = 0;
    for (long i = 0; i < np; i++) {
        long bx0 = bin_of(p[i].x0, x0, g->sx, nb), bx1 = bin_of(p[i].x1, x0, g->sx, nb);
        long by0 = bin_of(p[i].y0, y0, g->sy, nb), by1 = bin_of(p[i].y1, y0, g->sy, nb);
        for (long by = by0; by <= by1; by++)
            for (long bx = bx0; bx <= bx1; bx++) g->start[by * nb + bx + 1]++;
        total += (bx1 - bx0 + 1) * (by1 - by0 + 1);
    }
    for (long b = 0; b < nb * nb; b++) g->start[b + 1] += g->start[b];
    g->items = (long *)malloc(sizeof(long) * (size_t)(total + 1));
    long *fill = (long *)malloc(sizeof(long) * (size_t)(nb * nb));
    if (!g->items || !fill) { free(fill); return 0; }
    memcpy(fill, g->start, sizeof(long) * (size_t)(nb * nb));
    for (long i = 0; i < np; i++) {
        long bx0 = bin_of(p[i].x0, x0, g->sx, nb), bx1 = bin_of(p[i].x1, x0, g->sx, nb);
        long by0 = bin_of(p[i].y0, y0, g->sy, nb), by1 = bin_of(p[i].y1, y0, g->sy, nb);
        for (long by = by0; by <= by1; by++)
            for (long bx = bx0; bx <= bx1; bx++) g->items[fill[by * nb + bx]++] = i;
    }
    free(fill);
    return 1;
}

static void bins_free(psr_bins *g) {
    free(g->start);
    free(g->items);
}

typedef struct {
    double *t0, *t1;
    long n, cap;
} psr_intervals;

static int intervals_push(psr_intervals *v, double a, double b) {
    if (v->n == v->cap) {
        long cap = v->cap ? 2 * v->cap : 64;
        double *t0 = (double *)realloc(v->t0, sizeof(double) * (size_t)cap);
        if (!t0) return 0;
        v->t0 = t0;
        double *t1 = (double *)realloc(v->t1, sizeof(double) * (size_t)cap);
        if (!t1) return 0;
        v->t1 = t1;
        v->cap = cap;
    }
    long i = v->n++;
    while (i > 0 && v->t0[i - 1] > a) { v->t0[i] = v->t0[i - 1]; v->t1[i] = v->t1[i - 1]; i--; }
    v->t0[i] = a;
    v->t1[i] = b;
    return 1;
}

/* Which polygon edges to integrate: an edge that two polygons share with opposite
 * directions (neighbouring cells of one sheet) lies inside their union and its two
 * copies cancel: both are skipped; of an edge shared with the same direction (a fold
 * line) the first copy is kept. Neighbours share their corners bit for bit, so a hash
 * of the exact coordinates finds them. skip[4 * i + e] is set for edge e of polygon i.
 * Returns 0 when out of memory. */
static unsigned long long hash_edge(double ax, double ay, double bx, double by) {
    double v[4] = {ax, ay, bx, by};
    unsigned long long h = 1469598103934665603ULL, w;
    for (int k = 0; k < 4; k++) {
        memcpy(&w, v + k, sizeof(w));
        h ^= w;
        h *= 1099511628211ULL;
        h ^= h >> 29;
    }
    return h;
}

static int mark_shared_edges(const psr_poly *p, long np, signed char *skip) {
    long cap = 16;
    while (cap < 8 * np) cap *= 2;
    long *slot = (long *)malloc(sizeof(long) * (size_t)cap);
    if (!slot) return 0;
    for (long k = 0; k < cap; k++) slot[k] = -1;
    memset(skip, 0, (size_t)(4 * np));
    for (long i = 0; i < np; i++) {
        for (int e = 0; e < p[i].n; e++) {
            int f = e + 1 == p[i].n ? 0 : e + 1;
            double ax = p[i].x[e], ay = p[i].y[e], bx = p[i].x[f], by = p[i].y[f];
            /* the key does not depend on the direction */
            int forward = ax < bx || (ax == bx && ay < by);
            unsigned long long h = forward ? hash_edge(ax, ay, bx, by) : hash_edge(bx, by, ax, ay);
            long k = (long)(h & (unsigned long long)(cap - 1));
            for (;; k = (k + 1) & (cap - 1)) {
                long id = slot[k];
                if (id < 0) { slot[k] = 4 * i + e; break; }
                long j = id / 4;
                int g = (int)(id % 4), gn = g + 1 == p[j].n ? 0 : g + 1;
                double cx = p[j].x[g], cy = p[j].y[g], dx = p[j].x[gn], dy = p[j].y[gn];
                if (cx == ax && cy == ay && dx == bx && dy == by) { skip[4 * i + e] = 1; break; }
                if (cx == bx && cy == by && dx == ax && dy == ay) { skip[4 * i + e] = 1; skip[id] = 1; break; }
            }
        }
    }
    free(slot);
    return 1;
}

/* Union of the polygons p[0..np): its area, and (q non-NULL) the area of its part
 * inside q. Returns 0 when out of memory. */
static int union_area(const psr_poly *p, long np, const psr_region *q, double ox, double oy,
                      double *area, double *area_q) {
    *area = 0.0;
    *area_q = 0.0;
    if (np == 0) return 1;
    psr_bins g;
    if (!bins_build(&g, p, np)) { bins_free(&g); return 0; }
    long *stamp = (long *)malloc(sizeof(long) * (size_t)np);
    double *ts = q ? (double *)malloc(sizeof(double) * (size_t)(q->n + 1)) : NULL;
    signed char *skip = (signed char *)malloc((size_t)(4 * np));
    psr_intervals cov = {NULL, NULL, 0, 0};
    if (!stamp || !skip || (q && !ts) || !mark_shared_edges(p, np, skip)) {
        free(stamp); free(ts); free(skip); bins_free(&g); return 0;
    }
    for (long i = 0; i < np; i++) stamp[i] = -1;
    long query = 0;
    int ok = 1;
    double total = 0.0, total_q = 0.0;
    for (long i = 0; i < np && ok; i++) {
        const psr_poly *pi = p + i;
        for (int e = 0; e < pi->n && ok; e++) {
            if (skip[4 * i + e]) continue;
            int f = e + 1 == pi->n ? 0 : e + 1;
            double ax = pi->x[e], ay = pi->y[e], bx = pi->x[f], by = pi->y[f];
            double dx = bx - ax, dy = by - ay;
            double ex0 = ax < bx ? ax : bx, ex1 = ax < bx ? bx : ax;
            double ey0 = ay < by ? ay : by, ey1 = ay < by ? by : ay;
            long bx0 = bin_of(ex0, g.x0, g.sx, g.nb), bx1 = bin_of(ex1, g.x0, g.sx, g.nb);
            long by0 = bin_of(ey0, g.y0, g.sy, g.nb), by1 = bin_of(ey1, g.y0, g.sy, g.nb);
            query++;
            stamp[i] = query;
            cov.n = 0;
            for (long yb = by0; yb <= by1 && ok; yb++) {
                for (long xb = bx0; xb <= bx1 && ok; xb++) {
                    long b = yb * g.nb + xb;
                    for (long s = g.start[b]; s < g.start[b + 1]; s++) {
                        long j = g.items[s];
                        if (stamp[j] == query) continue;
                        stamp[j] = query;
                        const psr_poly *pj = p + j;
                        if (pj->x1 < ex0 || pj->x0 > ex1 || pj->y1 < ey0 || pj->y0 > ey1) continue;
                        /* an edge on pj's boundary (a shared edge) is not inside it */
                        double t0, t1;
                        if (clip_convex(pj, ax, ay, dx, dy, &t0, &t1) && !intervals_push(&cov, t0, t1)) { ok = 0; break; }
                    }
                }
            }
            if (!ok) continue;
            int m = q ? region_crossings(q, ax, ay, dx, dy, ts) : 0;
            double u = 0.0;
            for (long k = 0; k <= cov.n; k++) {
                double e0 = k < cov.n ? cov.t0[k] : 1.0;
                if (e0 > u) {
                    total += piece(ax, ay, dx, dy, u, e0, ox, oy);
                    if (q) total_q += piece_in(ax, ay, dx, dy, u, e0, ts, m, ox, oy);
                }
                if (k < cov.n && cov.t1[k] > u) u = cov.t1[k];
                if (u >= 1.0) break;
            }
        }
    }
    /* The boundary of q inside the union: the parts of q's edges inside a polygon, and
     * the gaps between those whose side inside q is inside the union all the same (an
     * edge of q along edges that neighbouring cells share lies inside no polygon's
     * interior, but inside the union: the point just inside q beside the gap's middle
     * tells, the gaps cut where a polygon's vertex lies on the edge). */
    double *on = NULL;
    long on_cap = 0;
    if (q && ok) {
        for (long k = 0; k < q->n && ok; k++) {
            long j = k + 1 == q->n ? 0 : k + 1;
            double ax = q->x[k], ay = q->y[k], dx = q->x[j] - ax, dy = q->y[j] - ay;
            double ex0 = dx > 0 ? ax : ax + dx, ex1 = dx > 0 ? ax + dx : ax;
            double ey0 = dy > 0 ? ay : ay + dy, ey1 = dy > 0 ? ay + dy : ay;
            double len2 = dx * dx + dy * dy;
            long non = 0;
            cov.n = 0;
            for (long i = 0; i < np && ok; i++) {
                const psr_poly *pi = p + i;
                if (pi->x1 < ex0 || pi->x0 > ex1 || pi->y1 < ey0 || pi->y0 > ey1) continue;
                double t0, t1;
                if (clip_convex(pi, ax, ay, dx, dy, &t0, &t1) && !intervals_push(&cov, t0, t1)) { ok = 0; break; }
                for (int v = 0; v < pi->n; v++) {
                    if (cross2(dx, dy, pi->x[v] - ax, pi->y[v] - ay) != 0.0 || !(len2 > 0.0)) continue;
                    double t = ((pi->x[v] - ax) * dx + (pi->y[v] - ay) * dy) / len2;
                    if (!(t > 0.0 && t < 1.0)) continue;
                    if (non == on_cap) {
                        long cap = on_cap ? 2 * on_cap : 64;
                        double *grown = (double *)realloc(on, sizeof(double) * (size_t)cap);
                        if (!grown) { ok = 0; break; }
                        on = grown;
                        on_cap = cap;
                    }
                    on[non++] = t;
                }
            }
            if (!ok) break;
            for (long a = 1; a < non; a++) {  /* insertion sort: few, and only on degenerate edges */
                double t = on[a];
                long b = a;
                while (b > 0 && on[b - 1] > t) { on[b] = on[b - 1]; b--; }
                on[b] = t;
            }
            double len = sqrt(len2), eps = 1e-9 * (len > 1.0 ? len : 1.0);
            double nx = len > 0.0 ? -dy / len : 0.0, ny = len > 0.0 ? dx / len : 0.0; /* into q */
            double u = 0.0;
            long next_on = 0;
            for (long c = 0; c <= cov.n; c++) {
                double s0 = c < cov.n ? cov.t0[c] : 1.0;
                /* the gap [u, s0), cut at the vertices on the edge */
                while (u < s0) {
                    while (next_on < non && on[next_on] <= u) next_on++;
                    double e = next_on < non && on[next_on] < s0 ? on[next_on] : s0;
                    /* inside the union on both sides of q's edge there: an edge of q along
                     * edges neighbours share. Inside on q's side only, q's edge runs along
                     * the union's outline, whose own edge counts it already. */
                    double mt = 0.5 * (u + e);
                    int inside = 1;
                    for (int side = 1; side >= -1 && inside; side -= 2) {
                        double mx = ax + mt * dx + side * eps * nx, my = ay + mt * dy + side * eps * ny;
                        int here = 0;
                        long b = bin_of(my, g.y0, g.sy, g.nb) * g.nb + bin_of(mx, g.x0, g.sx, g.nb);
                        for (long it = g.start[b]; it < g.start[b + 1] && !here; it++) {
                            const psr_poly *pi = p + g.items[it];
                            if (mx < pi->x0 || mx > pi->x1 || my < pi->y0 || my > pi->y1) continue;
                            here = 1;
                            for (int v = 0; v < pi->n && here; v++) {
                                int w = v + 1 == pi->n ? 0 : v + 1;
                                here = cross2(pi->x[w] - pi->x[v], pi->y[w] - pi->y[v], mx - pi->x[v], my - pi->y[v]) > 0.0;
                            }
                        }
                        inside = here;
                    }
                    if (inside && e > u) total_q += piece(ax, ay, dx, dy, u, e, ox, oy);
                    u = e;
                }
                if (c == cov.n) break;
                double s1 = cov.t1[c];
                if (s1 > u) {
                    total_q += piece(ax, ay, dx, dy, u > s0 ? u : s0, s1, ox, oy);
                    u = s1;
                }
            }
        }
    }
    free(on);
    free(cov.t0);
    free(cov.t1);
    free(stamp);
    free(ts);
    free(skip);
    bins_free(&g);
    *area = total;
    *area_q = total_q;
    return ok;
}

/* Area of the convex polygon c inside q (the same boundary formula for one polygon). */
static double clipped_area(const psr_poly *c, const psr_region *q, double *ts) {
    double ox = c->x[0], oy = c->y[0], total = 0.0;
    for (int e = 0; e < c->n; e++) {
        int f = e + 1 == c->n ? 0 : e + 1;
        double ax = c->x[e], ay = c->y[e], dx = c->x[f] - ax, dy = c->y[f] - ay;
        int m = region_crossings(q, ax, ay, dx, dy, ts);
        total += piece_in(ax, ay, dx, dy, 0.0, 1.0, ts, m, ox, oy);
    }
    for (long k = 0; k < q->n; k++) {
        long j = k + 1 == q->n ? 0 : k + 1;
        double ax = q->x[k], ay = q->y[k], dx = q->x[j] - ax, dy = q->y[j] - ay;
        double t0, t1;
        if (clip_convex(c, ax, ay, dx, dy, &t0, &t1)) total += piece(ax, ay, dx, dy, t0, t1, ox, oy);
    }
    return total;
}

static int region_contains(const psr_region *q, double px, double py) {
    if (px < q->x0 || px > q->x1 || py < q->y0 || py > q->y1) return 0;
    int inside = 0;
    for (long k = 0, j = q->n - 1; k < q->n; j = k++) {
        if ((q->y[k] > py) != (q->y[j] > py)) {
            double xc = q->x[k] + (py - q->y[k]) * (q->x[j] - q->x[k]) / (q->y[j] - q->y[k]);
            if (px < xc) inside = !inside;
        }
    }
    return inside;
}

/* Cell (i, j) of the n x n grid of images (x, y) as a counter-clockwise polygon; a cell
 * that is not convex becomes its triangle t (0: p0 p1 p2, 1: p0 p2 p3). Returns 0 where
 * that triangle has no area. */
static int cell_poly(long n, const double *x, const double *y, long i, long j, int tri, double orientation,
                     psr_poly *p) {
    long c[4] = {i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1};
    /* + 0.0: -0.0 becomes +0.0, so that equal corners have equal bits (the shared-edge hash) */
    if (tri < 0) {
        p->n = 4;
        for (int k = 0; k < 4; k++) {
            int s = orientation > 0 ? k : 3 - k;
            p->x[k] = x[c[s]] + 0.0;
            p->y[k] = y[c[s]] + 0.0;
        }
    } else {
        int v[3] = {0, tri == 0 ? 1 : 2, tri == 0 ? 2 : 3};
        double ax = x[c[v[0]]] + 0.0, ay = y[c[v[0]]] + 0.0, bx = x[c[v[1]]] + 0.0, by = y[c[v[1]]] + 0.0,
               cx = x[c[v[2]]] + 0.0, cy = y[c[v[2]]] + 0.0;
        double twice = cross2(bx - ax, by - ay, cx - ax, cy - ay);
        if (!(twice != 0.0)) return 0;
        p->n = 3;
        p->x[0] = ax; p->y[0] = ay;
        if (twice > 0) { p->x[1] = bx; p->y[1] = by; p->x[2] = cx; p->y[2] = cy; }
        else { p->x[1] = cx; p->y[1] = cy; p->x[2] = bx; p->y[2] = by; }
    }
    poly_box(p);
    return 1;
}

/* Per cell of the n x n grid of images (x, y): |signed area|, kind (1 convex with the
 * orientation of the sheet through home, -1 convex with the other, 0 neither),
 * bounding box (lower, upper: 2 x (n-1)^2, roll then pitch). The orientation is the
 * sign of the signed area of cell home (or, where that is not a number or 0, the more
 * frequent sign); it is returned. The arithmetic is that of workspace._Cells (numpy). */
double psr_cells(long n, const double *x, const double *y, long home, double *area, signed char *kind,
                 double *lower, double *upper) {
    long m = n - 1, nc = m * m;
    for (long i = 0; i < m; i++) {
        for (long j = 0; j < m; j++) {
            long c[4] = {i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1};
            double s = 0.0;
            for (int k = 0; k < 4; k++) s += x[c[k]] * y[c[(k + 1) % 4]] - x[c[(k + 1) % 4]] * y[c[k]];
            area[i * m + j] = 0.5 * s;
        }
    }
    double orientation;
    if (isfinite(area[home]) && area[home] != 0.0) {
        orientation = area[home] > 0 ? 1.0 : -1.0;
    } else {
        long pos = 0, neg = 0;
        for (long c = 0; c < nc; c++) { pos += area[c] > 0; neg += area[c] < 0; }
        orientation = pos >= neg ? 1.0 : -1.0;
    }
    for (long i = 0; i < m; i++) {
        for (long j = 0; j < m; j++) {
            long c[4] = {i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1};
            double xs[4], ys[4], ex[4], ey[4];
            for (int k = 0; k < 4; k++) { xs[k] = x[c[k]]; ys[k] = y[c[k]]; }
            for (int k = 0; k < 4; k++) { ex[k] = xs[(k + 1) % 4] - xs[k]; ey[k] = ys[(k + 1) % 4] - ys[k]; }
            int regular = 1, reversed = 1;
            for (int k = 0; k < 4; k++) {
                double t = ex[k] * ey[(k + 1) % 4] - ey[k] * ex[(k + 1) % 4];
                regular &= t * orientation > 0;
                reversed &= t * orientation < 0;
            }
            long o = i * m + j;
            area[o] = fabs(area[o]);
            kind[o] = regular ? 1 : reversed ? -1 : 0;
            double x0 = xs[0], x1 = xs[0], y0 = ys[0], y1 = ys[0];
            int nan = isnan(xs[0]) || isnan(ys[0]);
            for (int k = 1; k < 4; k++) {
                nan |= isnan(xs[k]) || isnan(ys[k]);
                if (xs[k] < x0) x0 = xs[k];
                if (xs[k] > x1) x1 = xs[k];
                if (ys[k] < y0) y0 = ys[k];
                if (ys[k] > y1) y1 = ys[k];
            }
            if (nan) x0 = x1 = y0 = y1 = NAN;
            lower[o] = x0; lower[nc + o] = y0;
            upper[o] = x1; upper[nc + o] = y1;
        }
    }
    return orientation;
}

/* The boundary area: the valid parts of the cells the constraint boundary cuts.
 *
 * Each constraint is a margin, smooth in the slider heights, that holds where >= 0. On
 * each triangle (p0 p1 p2), (p0 p2 p3) of a cell the margins are taken linear, as the
 * map to (roll, pitch) is: the valid part is the triangle's image clipped by every
 * margin in turn (Sutherland-Hodgman, a crossing interpolated along the edge it cuts, as
 * marching squares does), a convex polygon. Linear interpolation of smooth functions
 * puts the boundary within O(h^2) of the true one, so the area converges at second
 * order where the cell union (whole cells only) converges at first. */
typedef struct {
    double x, y, m[PSR_MAXK];
} psr_vertex;

/* The crossing of margin k on the edge (a, b), where it changes sign: computed from the
 * edge's ends in a fixed order, so that the two cells sharing an edge find the same point
 * bit for bit. */
static void crossing(const psr_vertex *a, const psr_vertex *b, long K, int k, psr_vertex *out) {
    if (b->x < a->x || (b->x == a->x && b->y < a->y)) { const psr_vertex *t = a; a = b; b = t; }
    double s = a->m[k] / (a->m[k] - b->m[k]);
    out->x = a->x + s * (b->x - a->x);
    out->y = a->y + s * (b->y - a->y);
    for (long j = 0; j < K; j++) out->m[j] = a->m[j] + s * (b->m[j] - a->m[j]);
    out->m[k] = 0.0;
}

/* The valid part of the triangle of points (pa, pb, pc) as a counter-clockwise convex
 * polygon of (px, py)[0..returned), PSR_MAXV at most; returns 0 where it is empty or has no
 * area. margins: point-major, K per point. */
static int valid_part(const double *x, const double *y, long K, const double *margins, long pa, long pb, long pc,
                      double *px, double *py) {
    psr_vertex buf[2][PSR_MAXV + 1];
    long pts[3] = {pa, pb, pc};
    int nv = 3, cur = 0;
    for (int v = 0; v < 3; v++) {
        buf[0][v].x = x[pts[v]];
        buf[0][v].y = y[pts[v]];
        for (long k = 0; k < K; k++) buf[0][v].m[k] = margins[pts[v] * K + k];
    }
    for (long k = 0; k < K && nv > 0; k++) {
        int any_out = 0;
        for (int v = 0; v < nv; v++) any_out |= !(buf[cur][v].m[k] >= 0.0);
        if (!any_out) continue;
        const psr_vertex *in = buf[cur];
        psr_vertex *res = buf[1 - cur];
        int nr = 0;
        for (int v = 0; v < nv && nr < PSR_MAXV; v++) {
            const psr_vertex *a = in + v, *b = in + (v + 1 == nv ? 0 : v + 1);
            int ia = a->m[k] >= 0.0, ib = b->m[k] >= 0.0;
            if (ia) res[nr++] = *a;
            if (ia != ib && nr < PSR_MAXV) crossing(a, b, K, (int)k, res + nr++);
        }
        nv = nr;
        cur = 1 - cur;
    }
    if (nv < 3) return 0;
    double twice = 0.0;
    const psr_vertex *w = buf[cur];
    for (int v = 0; v < nv; v++) {
        int u = v + 1 == nv ? 0 : v + 1;
        twice += cross2(w[v].x - w[0].x, w[v].y - w[0].y, w[u].x - w[0].x, w[u].y - w[0].y);
    }
    if (!(twice != 0.0)) return 0;
    /* counter-clockwise; -0.0 made +0.0 (the shared-edge hash reads the bits) and a vertex
     * equal to the one before it dropped (a crossing at a corner) */
    int m = 0;
    for (int v = 0; v < nv; v++) {
        int s = twice > 0 ? v : nv - 1 - v;
        double vx = w[s].x + 0.0, vy = w[s].y + 0.0;
        if (m > 0 && vx == px[m - 1] && vy == py[m - 1]) continue;
        px[m] = vx;
        py[m] = vy;
        m++;
    }
    while (m > 1 && px[m - 1] == px[0] && py[m - 1] == py[0]) m--;
    return m >= 3 ? m : 0;
}

/* A convex counter-clockwise polygon of nv vertices as the fan (0 1 2 3), (0 3 4 5), ...
 * of convex quadrilaterals (a triangle last where nv is odd) into out; returns their number. The fan's diagonals are shared, in opposite directions, bit
 * for bit: inside the union, they cancel. */
static int fan(int nv, const double *px, const double *py, psr_poly *out) {
    /* The apex is the start of the shortest edge, so that edge belongs to the first chunk:
     * two nearly equal vertices (two crossings close together) would otherwise make a
     * sliver of a chunk whose edges lie along its neighbour's, within rounding, and the
     * union could take one for the other. */
    int apex = 0;
    double shortest = INFINITY;
    for (int v = 0; v < nv; v++) {
        int w = v + 1 == nv ? 0 : v + 1;
        double len = (px[w] - px[v]) * (px[w] - px[v]) + (py[w] - py[v]) * (py[w] - py[v]);
        if (len < shortest) { shortest = len; apex = v; }
    }
    int k = 0;
    for (int a = 1; a + 1 < nv; a += 2) {
        int idx[4] = {0, a, a + 1, a + 2}, m = a + 2 < nv ? 4 : 3;
        psr_poly *p = out + k;
        for (int v = 0; v < m; v++) {
            int src = (apex + idx[v]) % nv;
            p->x[v] = px[src];
            p->y[v] = py[src];
        }
        /* every chunk is kept, one of no area too: dropping it would leave its neighbours'
         * diagonals without their opposite copies, and their integrals would not cancel */
        p->n = m;
        poly_box(p);
        k++;
    }
    return k;
}

/* The valid parts of a cell from its corners 0..3 (images cx, cy; margins cm[corner * K + k]),
 * its two triangles (0 1 2), (0 2 3) as cell_poly splits it, as convex pieces of at most
 * four vertices into out[0 .. 2 PSR_CHUNKS); returns their number. */
static int corner_valid_parts(const double *cx, const double *cy, long K, const double *cm, psr_poly *out) {
    double px[PSR_MAXV], py[PSR_MAXV];
    int np = fan(valid_part(cx, cy, K, cm, 0, 1, 2, px, py), px, py, out);
    np += fan(valid_part(cx, cy, K, cm, 0, 2, 3, px, py), px, py, out + np);
    return np;
}

/* The same for cell (i, j) of the grid, margins n^2 x K (point-major). */
static int cell_valid_parts(long n, const double *x, const double *y, long K, const double *margins, long i, long j,
                            psr_poly *out) {
    long c[4] = {i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1};
    double cx[4], cy[4], cm[4 * PSR_MAXK];
    for (int v = 0; v < 4; v++) {
        cx[v] = x[c[v]];
        cy[v] = y[c[v]];
        for (long k = 0; k < K; k++) cm[v * K + k] = margins[c[v] * K + k];
    }
    return corner_valid_parts(cx, cy, K, cm, out);
}

static double poly_area(const psr_poly *p) {
    double twice = 0.0;
    for (int v = 1; v + 1 < p->n; v++)
        twice += cross2(p->x[v] - p->x[0], p->y[v] - p->y[0], p->x[v + 1] - p->x[0], p->y[v + 1] - p->y[0]);
    return 0.5 * twice;
}

typedef struct {
    psr_poly *p;
    long n, cap;
} psr_polys;

/* Room for k more polygons; 0 when out of memory. */
static int polys_reserve(psr_polys *v, long k) {
    if (v->n + k <= v->cap) return 1;
    long cap = v->cap ? v->cap : 256;
    while (cap < v->n + k) cap *= 2;
    psr_poly *p = (psr_poly *)realloc(v->p, sizeof(psr_poly) * (size_t)cap);
    if (!p) return 0;
    v->p = p;
    v->cap = cap;
    return 1;
}

/* Exact area of the union of the images of the cells in mask ((n-1)^2, 0/1), and of its
 * part inside q (nq > 0 vertices, counter-clockwise; out[1] = 0 where nq == 0).
 * kind, area, lower, upper: psr_cells; fold: the cells that enter the union (psr.workspace
 * passes every cell of mask and cut: a cell left out is summed where its bounding box
 * meets no united cell, which is exact only where no sheet overlaps it). Convex cells
 * enter as quadrilaterals, the others as their two triangles. cut (NULL: none): cells the
 * constraint boundary cuts, which enter as their valid parts under the K margins
 * (n^2 x K, point-major; see valid_part) instead of whole. Returns 0, or -2 when out of memory. */
int psr_mask_area(long n, const double *x, const double *y, double orientation, const signed char *kind,
                  const double *area, const double *lower, const double *upper, const signed char *mask,
                  const signed char *fold, long nq, const double *qx, const double *qy, long K,
                  const double *margins, const signed char *cut, double *out) {
    long m = n - 1, nc = m * m;
    if (K > PSR_MAXK) return -3;
    psr_region region = {nq, qx, qy, 0, 0, 0, 0};
    psr_region *q = nq > 0 ? &region : NULL;
    if (q) {
        region.x0 = region.x1 = qx[0];
        region.y0 = region.y1 = qy[0];
        for (long k = 1; k < nq; k++) {
            if (qx[k] < region.x0) region.x0 = qx[k];
            if (qx[k] > region.x1) region.x1 = qx[k];
            if (qy[k] < region.y0) region.y0 = qy[k];
            if (qy[k] > region.y1) region.y1 = qy[k];
        }
    }
    psr_polys polys = {NULL, 0, 0};
    double *ts = (double *)malloc(sizeof(double) * (size_t)(nq + 1));
    signed char *inside = q ? (signed char *)malloc((size_t)(n * n)) : NULL;
    if (!ts || (q && !inside) || !polys_reserve(&polys, 256)) { free(polys.p); free(ts); free(inside); return -2; }
    if (q) memset(inside, -1, (size_t)(n * n));
    for (long c = 0; c < nc; c++) {
        if (!fold[c]) continue;
        long i = c / m, j = c % m;
        if (!polys_reserve(&polys, 2 * PSR_CHUNKS)) { free(polys.p); free(ts); free(inside); return -2; }
        psr_poly *p = polys.p + polys.n;
        if (cut && cut[c]) {
            polys.n += cell_valid_parts(n, x, y, K, margins, i, j, p);
        } else if (kind[c] != 0) {
            /* convex: its own orientation is the sheet's (kind 1) or the other (kind -1) */
            polys.n += cell_poly(n, x, y, i, j, -1, kind[c] > 0 ? orientation : -orientation, p);
        } else {
            polys.n += cell_poly(n, x, y, i, j, 0, orientation, p);
            polys.n += cell_poly(n, x, y, i, j, 1, orientation, polys.p + polys.n);
        }
    }
    long nfold = polys.n;
    /* The bins of F serve only the cells outside it; where F holds every cell (as the
     * study calls it) there are none, and union_area bins the polygons itself: building
     * them here too cost a twentieth of the areas. */
    long rest = 0;
    for (long c = 0; c < nc && !rest; c++) rest = (mask[c] || (cut && cut[c])) && !fold[c];
    psr_bins g = {0, 0, 0, 0, 0, NULL, NULL};
    if (nfold > 0 && rest && !bins_build(&g, polys.p, nfold)) {
        bins_free(&g); free(polys.p); free(ts); free(inside); return -2;
    }
    double sum = 0.0, sum_q = 0.0;
    for (long c = 0; c < nc; c++) {
        int is_cut = cut && cut[c];
        if ((!mask[c] && !is_cut) || fold[c]) continue;
        long i = c / m, j = c % m;
        double x0 = lower[c], y0 = lower[nc + c], x1 = upper[c], y1 = upper[nc + c];
        int near = 0;
        if (nfold > 0 && !(x1 < g.x0 || y1 < g.y0 || x0 > g.x0 + g.nb * g.sx || y0 > g.y0 + g.nb * g.sy)) {
            long bx0 = bin_of(x0, g.x0, g.sx, g.nb), bx1 = bin_of(x1, g.x0, g.sx, g.nb);
            long by0 = bin_of(y0, g.y0, g.sy, g.nb), by1 = bin_of(y1, g.y0, g.sy, g.nb);
            for (long yb = by0; yb <= by1 && !near; yb++)
                for (long xb = bx0; xb <= bx1 && !near; xb++) {
                    long b = yb * g.nb + xb;
                    for (long s = g.start[b]; s < g.start[b + 1]; s++) {
                        const psr_poly *pf = polys.p + g.items[s];
                        if (!(pf->x1 < x0 || pf->x0 > x1 || pf->y1 < y0 || pf->y0 > y1)) { near = 1; break; }
                    }
                }
        }
        if (is_cut) {
            /* the valid parts of a cut cell: summed (clipped to q) where the cell is far
             * from F, as whole cells are; united with F where it is near */
            if (!polys_reserve(&polys, 2 * PSR_CHUNKS)) {
                bins_free(&g); free(polys.p); free(ts); free(inside); return -2;
            }
            psr_poly *p = polys.p + polys.n;
            int k = cell_valid_parts(n, x, y, K, margins, i, j, p);
            if (near) { polys.n += k; continue; }
            for (int e = 0; e < k; e++) {
                sum += poly_area(p + e);
                if (q) sum_q += clipped_area(p + e, q, ts);
            }
            continue;
        }
        if (near) {
            if (!polys_reserve(&polys, 1)) { bins_free(&g); free(polys.p); free(ts); free(inside); return -2; }
            cell_poly(n, x, y, i, j, -1, orientation, polys.p + polys.n);
            polys.n++;
            continue;
        }
        sum += area[c];
        if (!q) continue;
        /* as workspace._clipped_sum: whole where every corner is inside q and no vertex of
         * q lies in the cell's box, nothing where no corner is inside and no vertex in the
         * box, else clipped */
        long corner[4] = {i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1};
        int all = 1, any = 0;
        for (int k = 0; k < 4; k++) {
            long pt = corner[k];
            if (inside[pt] < 0) inside[pt] = (signed char)region_contains(q, x[pt], y[pt]);
            all &= inside[pt];
            any |= inside[pt];
        }
        int vertex = 0;
        for (long k = 0; k < nq && !vertex; k++) vertex = x0 <= qx[k] && qx[k] <= x1 && y0 <= qy[k] && qy[k] <= y1;
        if (all && !vertex) {
            sum_q += area[c];
        } else if (any || vertex) {
            psr_poly cell;
            cell_poly(n, x, y, i, j, -1, orientation, &cell);
            sum_q += clipped_area(&cell, q, ts);
        }
    }
    bins_free(&g);
    /* a local origin keeps the boundary sums' terms small */
    double ox = 0.0, oy = 0.0;
    if (polys.n > 0) { ox = polys.p[0].x[0]; oy = polys.p[0].y[0]; }
    double u = 0.0, u_q = 0.0;
    int ok = union_area(polys.p, polys.n, q, ox, oy, &u, &u_q);
    free(polys.p);
    free(ts);
    free(inside);
    if (!ok) return -2;
    out[0] = sum + u;
    out[1] = sum_q + u_q;
    return 0;
}

/* Pieces (edge-connected groups of cells) of an m1 x m2 cell mask, by runs along rows
 * and union-find; work: 2 * m2 longs per row pair, allocated here. */
static long find_root(long *parent, long a) {
    while (parent[a] != a) { parent[a] = parent[parent[a]]; a = parent[a]; }
    return a;
}

typedef struct {
    long *parent, *run_start, *run_end, *run_id;
    long cap;
} psr_runs;

static long count_pieces(long m1, long m2, const signed char *mask, psr_runs *r) {
    long nruns = 0, prev_first = 0, prev_count = 0, pieces = 0;
    for (long i = 0; i < m1; i++) {
        long first = nruns;
        const signed char *row = mask + i * m2;
        long j = 0;
        while (j < m2) {
            while (j < m2 && !row[j]) j++;
            if (j >= m2) break;
            long s = j;
            while (j < m2 && row[j]) j++;
            if (nruns == r->cap) {
                long cap = 2 * r->cap + 64;
                long *a = (long *)realloc(r->parent, sizeof(long) * (size_t)cap);
                if (!a) return -1;
                r->parent = a;
                a = (long *)realloc(r->run_start, sizeof(long) * (size_t)cap);
                if (!a) return -1;
                r->run_start = a;
                a = (long *)realloc(r->run_end, sizeof(long) * (size_t)cap);
                if (!a) return -1;
                r->run_end = a;
                r->cap = cap;
            }
            r->run_start[nruns] = s;
            r->run_end[nruns] = j;
            r->parent[nruns] = nruns;
            pieces++;
            /* join the runs of the row above that share a column with this one */
            for (long k = prev_first; k < prev_first + prev_count; k++) {
                if (r->run_end[k] <= s) continue;
                if (r->run_start[k] >= j) break;
                long a = find_root(r->parent, k), b = find_root(r->parent, nruns);
                if (a != b) { r->parent[a] = b; pieces--; }
            }
            nruns++;
        }
        prev_first = first;
        prev_count = nruns - first;
    }
    return pieces;
}

/* Pieces of one cell mask (m1 x m2, 0/1); -1 when out of memory. */
long psr_pieces(long m1, long m2, const signed char *mask) {
    psr_runs r = {NULL, NULL, NULL, NULL, 0};
    long p = count_pieces(m1, m2, mask, &r);
    free(r.parent); free(r.run_start); free(r.run_end);
    return p;
}

/* For each mounting angle g[k] (degrees), the cell-union and the boundary areas and the
 * pieces. A cell is whole where lo <= g <= hi (lo, hi per cell: the largest gamma_min and
 * the smallest gamma_max of its corners, NaN never), cut where one to three of its
 * corners are valid at g (base[point] and gmin <= g <= gmax there) and every margin is
 * finite at its four corners. A cut cell's valid part is clipped by the K0 base margins
 * (n^2 x K0, point-major: Eqs. 14-16) and the three ball-joint margins
 * (u_i sin g + w_i cos g) / l - cos_limit (u, w: n^2 x 3). areas_cells, areas_boundary:
 * the sums over the cells (exact where every whole and cut cell is regular: irregular[k]
 * counts those that are not, whose angle the caller scores with the exact union);
 * pieces: of the whole cells. Returns 0, -2 when out of memory, -3 when K0 + 3 > PSR_MAXK. */
int psr_boundary_interval_scores(long n, const double *x, const double *y, const double *lo, const double *hi,
                                 const double *area, const signed char *kind, const signed char *base,
                                 const double *gmin, const double *gmax, long K0, const double *base_margins,
                                 const double *u, const double *w, double l, double cos_limit, long ng, const double *g,
                                 double *areas_cells, double *areas_boundary, long long *pieces,
                                 long long *irregular) {
    long m = n - 1, nc = m * m, npt = n * n, K = K0 + 3;
    if (K > PSR_MAXK) return -3;
    /* the cells that can be whole or cut at any angle: those with a corner valid at some angle */
    long i0 = m, i1 = -1, j0 = m, j1 = -1;
    for (long p = 0; p < npt; p++) {
        if (base[p] && gmin[p] <= gmax[p]) {
            long i = p / n, j = p % n;
            long a0 = i > 0 ? i - 1 : 0, a1 = i < m ? i : m - 1, b0 = j > 0 ? j - 1 : 0, b1 = j < m ? j : m - 1;
            if (a0 < i0) i0 = a0;
            if (a1 > i1) i1 = a1;
            if (b0 < j0) j0 = b0;
            if (b1 > j1) j1 = b1;
        }
    }
    signed char *mask = (signed char *)malloc((size_t)nc + 1);
    /* per cell, the hull of its valid corners' angle intervals: outside it no corner is
     * valid, so most cells are passed over with two comparisons per angle */
    double *hull = (double *)malloc(sizeof(double) * (size_t)(2 * nc + 1));
    psr_runs r = {NULL, NULL, NULL, NULL, 0};
    if (!mask || !hull) { free(mask); free(hull); return -2; }
    for (long c = 0; c < nc; c++) {
        long i = c / m, j = c % m;
        long pt[4] = {i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1};
        double a = INFINITY, b = -INFINITY;
        for (int e = 0; e < 4; e++) {
            long q = pt[e];
            if (base[q] && gmin[q] <= gmax[q]) {
                if (gmin[q] < a) a = gmin[q];
                if (gmax[q] > b) b = gmax[q];
            }
        }
        hull[2 * c] = a;
        hull[2 * c + 1] = b;
    }
    int status = 0;
    for (long k = 0; k < ng; k++) {
        double v = g[k], total = 0.0, extra = 0.0;
        long bad = 0;
        areas_cells[k] = areas_boundary[k] = 0.0;
        pieces[k] = irregular[k] = 0;
        if (i1 < 0) continue;
        double rad = v * 0.017453292519943295; /* pi / 180 */
        double sg = sin(rad), cg = cos(rad);
        long wd = j1 - j0 + 1;
        for (long i = i0; i <= i1; i++) {
            for (long j = j0; j <= j1; j++) {
                long c = i * m + j;
                int on = lo[c] <= v && v <= hi[c];
                mask[(i - i0) * wd + (j - j0)] = (signed char)on;
                if (on) {
                    total += area[c];
                    bad += kind[c] != 1;
                    continue;
                }
                if (!(hull[2 * c] <= v && v <= hull[2 * c + 1])) continue;
                long pt[4] = {i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1};
                int valid = 0;
                for (int e = 0; e < 4; e++) valid += base[pt[e]] && gmin[pt[e]] <= v && v <= gmax[pt[e]];
                if (valid == 0) continue;
                double cx[4], cy[4], cm[4 * PSR_MAXK];
                int finite = 1;
                for (int e = 0; e < 4 && finite; e++) {
                    long q = pt[e];
                    cx[e] = x[q];
                    cy[e] = y[q];
                    for (long b = 0; b < K0; b++) cm[e * K + b] = base_margins[q * K0 + b];
                    for (int a = 0; a < 3; a++) cm[e * K + K0 + a] = (u[q * 3 + a] * sg + w[q * 3 + a] * cg) / l - cos_limit;
                    finite = isfinite(cx[e]) && isfinite(cy[e]);
                    for (long b = 0; b < K && finite; b++) finite = isfinite(cm[e * K + b]);
                }
                if (!finite) continue;
                bad += kind[c] != 1;
                psr_poly parts[2 * PSR_CHUNKS];
                int np = corner_valid_parts(cx, cy, K, cm, parts);
                for (int e = 0; e < np; e++) extra += poly_area(parts + e);
            }
        }
        areas_cells[k] = total;
        areas_boundary[k] = total + extra;
        irregular[k] = bad;
        pieces[k] = count_pieces(i1 - i0 + 1, wd, mask, &r);
        if (pieces[k] < 0) { status = -2; break; }
    }
    free(mask);
    free(hull);
    free(r.parent); free(r.run_start); free(r.run_end);
    return status;
}

/* The boundary rule's cells from the point-major margins (n^2 x K) and images (x, y):
 * whole[c] where every margin holds at the cell's four corners, cut[c] where one to
 * three corners are valid and every margin and image is a number at all four (as
 * workspace.boundary_cells). work: n^2 bytes, allocated here. Returns 0, -2 when out of
 * memory. */
int psr_boundary_cells(long n, long K, const double *margins, const double *x, const double *y, signed char *whole,
                       signed char *cut) {
    long m = n - 1, npt = n * n;
    signed char *state = (signed char *)malloc((size_t)npt + 1); /* 0 not a number, 1 invalid, 2 valid */
    if (!state) return -2;
    for (long p = 0; p < npt; p++) {
        int finite = isfinite(x[p]) && isfinite(y[p]), ok = 1;
        const double *mp = margins + p * K;
        for (long k = 0; k < K && finite; k++) {
            finite = isfinite(mp[k]);
            ok &= mp[k] >= 0.0;
        }
        state[p] = (signed char)(finite ? 1 + ok : 0);
    }
    for (long i = 0; i < m; i++) {
        for (long j = 0; j < m; j++) {
            signed char a = state[i * n + j], b = state[(i + 1) * n + j], c = state[(i + 1) * n + j + 1],
                        d = state[i * n + j + 1];
            int valid = (a == 2) + (b == 2) + (c == 2) + (d == 2);
            int numbers = a && b && c && d;
            whole[i * m + j] = (signed char)(valid == 4);
            cut[i * m + j] = (signed char)(numbers && valid > 0 && valid < 4);
        }
    }
    free(state);
    return 0;
}

/* The ball-joint-free margins, point-major (n^2 x K0, K0 = 3 per constraint in force, in
 * the order Eq. 14, Eq. 15, Eq. 16; as workspace._point_margins): <a_i, t_i> (adr),
 * <a_i, z'> (adn), <a_i, z'>/l - eq16_threshold (anc), each n^2 x 3; NaN where not solved. */
void psr_base_margins(long npt, int eq14, int eq15, int eq16, double eq16_threshold, const double *adr,
                      const double *adn, const double *anc, const signed char *solved, double *out) {
    long K0 = 3L * ((eq14 != 0) + (eq15 != 0) + (eq16 != 0));
    for (long p = 0; p < npt; p++) {
        double *o = out + p * K0;
        if (!solved[p]) {
            for (long k = 0; k < K0; k++) o[k] = NAN;
            continue;
        }
        int k = 0;
        if (eq14) for (int a = 0; a < 3; a++) o[k++] = adr[p * 3 + a];
        if (eq15) for (int a = 0; a < 3; a++) o[k++] = adn[p * 3 + a];
        if (eq16) for (int a = 0; a < 3; a++) o[k++] = anc[p * 3 + a] - eq16_threshold;
    }
}
