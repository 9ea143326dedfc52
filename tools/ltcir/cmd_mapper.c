/* ltcir mapper, mapper-report, fit-lut, fit-mapper -- the LTC mapper: evaluate one state, report
 * the lobe error (docs/conventions.md) of the MLP and the LUT side by side, regenerate the classic LUT, train the MLP.
 * See docs/mapper.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "commands.h"
#include "ltcir/ggx.h"
#include "ltcir/mapper.h"
#include "ref/mapper_ref.h"

#define PI_D 3.14159265358979323846

static const double report_r[8] = {0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0};
static const double pub_lut[8] = {3.79, 2.98, 4.21, 7.65, 11.30, 15.10, 17.34, 6.06};
static const double pub_limit[8] = {0.23, 0.82, 2.43, 4.24, 6.36, 8.51, 9.00, 5.80};
static const double seed_t1[8] = {0.62, 0.2, 0.3, 1.02, 2.44, -1, -1, -1};

/* ---- file helpers ---- */
static int write_atomic(const char *path, const void *data, size_t size)
{
    char tmp[4096];
    FILE *f;
    if (strlen(path) + 8 >= sizeof tmp)
        return fprintf(stderr, "ltcir: path too long: %s\n", path), 1;
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    f = fopen(tmp, "wb");
    if (!f || fwrite(data, 1, size, f) != size || fclose(f) != 0) {
        fprintf(stderr, "ltcir: cannot write %s\n", tmp);
        return 1;
    }
    if (rename(tmp, path) != 0) {
        fprintf(stderr, "ltcir: cannot rename %s to %s\n", tmp, path);
        remove(tmp);
        return 1;
    }
    return 0;
}

static void *read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    long n;
    void *buf;
    if (!f)
        return NULL;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return NULL;
    }
    buf = malloc((size_t)n + 1);
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        fclose(f);
        return NULL;
    }
    fclose(f);
    *size = (size_t)n;
    return buf;
}

/* a growing text buffer for generated C files */
typedef struct text {
    char *s;
    size_t n, cap;
} text;

static void tprintf(text *t, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
#include <stdarg.h>
static void tprintf(text *t, const char *fmt, ...)
{
    va_list ap;
    int k;
    if (t->cap - t->n < 256) {
        t->cap = t->cap * 2 + 4096;
        t->s = (char *)realloc(t->s, t->cap);
        if (!t->s) {
            fprintf(stderr, "ltcir: out of memory\n");
            exit(1);
        }
    }
    va_start(ap, fmt);
    k = vsnprintf(t->s + t->n, t->cap - t->n, fmt, ap);
    va_end(ap);
    if (k > 0)
        t->n += (size_t)k;
}

/* weights: --weights FILE or the default */
typedef struct weights_src {
    ltc_mlp mlp;
    tool_arena ta;
    void *file;
    int loaded;
} weights_src;

static int load_weights(weights_src *w, const char *path)
{
    size_t size;
    ltc_error err;
    memset(w, 0, sizeof *w);
    if (!path) {
        ltc_mlp_default(&w->mlp);
        return 0;
    }
    w->file = read_file(path, &size);
    if (!w->file)
        return fprintf(stderr, "ltcir: cannot read %s\n", path), 1;
    if (tool_arena_init(&w->ta, ltc_mlp_read_bytes(size) + LTC_ARENA_BASE_ALIGN))
        return 1;
    w->loaded = 1;
    if (ltc_mlp_read(&w->mlp, w->file, size, &w->ta.arena, &err) != LTC_OK)
        return fprintf(stderr, "ltcir: %s: %s: %s\n", path, ltc_status_str(err.status), err.message), 1;
    return 0;
}

static void free_weights(weights_src *w)
{
    if (w->loaded)
        tool_arena_free(&w->ta);
    free(w->file);
}

static ltc__lobe_d to_d(const ltc_lobe_params *l)
{
    ltc__lobe_d p;
    p.theta_t = l->theta_t;
    p.amp = l->amplitude;
    p.m11 = l->m11;
    p.m22 = l->m22;
    p.m31 = l->m31;
    return p;
}

/* ---- ltcir mapper ---- */
/* the seven fields of a lobe, one `name value` a line, names prefixed with `prefix` */
static void print_lobe(const char *prefix, const ltc_lobe_params *l)
{
    static const char *const names[7] = {"theta_t", "amplitude", "m11", "m22", "m31", "fresnel_a", "fresnel_b"};
    const float v[7] = {l->theta_t, l->amplitude, l->m11, l->m22, l->m31, l->fresnel_a, l->fresnel_b};
    char name[32];
    int k;
    for (k = 0; k < 7; k++) {
        snprintf(name, sizeof name, "%s%s", prefix, names[k]);
        tool_print_value(name, v[k]);
    }
}

int cmd_mapper(int argc, char **argv)
{
    double theta = -1.0, rough = -1.0;
    const char *wpath = NULL;
    int use_lut = 0, deriv = 0, i, k;
    weights_src ws;
    ltc_mapper m;
    ltc_lobe_params l, dl;
    ltc_error err;
    float M[9];
    char name[16];
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--theta") && i + 1 < argc) {
            if (tool_parse_floats(argv[++i], &theta, 1) || theta < 0.0 || theta > 90.0)
                return fprintf(stderr, "ltcir mapper: --theta takes degrees in [0, 90]\n"), 2;
        } else if (!strcmp(argv[i], "--roughness") && i + 1 < argc) {
            if (tool_parse_floats(argv[++i], &rough, 1) || rough < 0.0 || rough > 1.0)
                return fprintf(stderr, "ltcir mapper: --roughness takes [0, 1]\n"), 2;
        } else if (!strcmp(argv[i], "--lut")) {
            use_lut = 1;
        } else if (!strcmp(argv[i], "--mlp")) {
            use_lut = 0;
        } else if (!strcmp(argv[i], "--weights") && i + 1 < argc) {
            wpath = argv[++i];
        } else if (!strcmp(argv[i], "--derivatives")) {
            deriv = 1;
        } else {
            fprintf(stderr, "usage: ltcir mapper --theta DEG --roughness R [--mlp | --lut] [--weights FILE] "
                            "[--derivatives]\n");
            return strcmp(argv[i], "--help") ? 2 : 0;
        }
    }
    if (theta < 0.0 || rough < 0.0)
        return fprintf(stderr, "usage: ltcir mapper --theta DEG --roughness R [--mlp | --lut]\n"), 2;
    if (load_weights(&ws, wpath))
        return free_weights(&ws), 1;
    if ((use_lut ? ltc_mapper_init_lut(&m, &err) : ltc_mapper_init_mlp(&m, &ws.mlp, &err)) != LTC_OK ||
        ltc_mapper_eval(&m, (float)(theta * PI_D / 180.0), (float)rough, &l, &dl, &err) != LTC_OK) {
        fprintf(stderr, "ltcir mapper: %s\n", err.message);
        free_weights(&ws);
        return 1;
    }
    print_lobe("", &l);
    ltc_lobe_params_matrix(&l, M);
    for (k = 0; k < 9; k++) {
        snprintf(name, sizeof name, "M_%d%d", k / 3, k % 3);
        tool_print_value(name, M[k]);
    }
    if (deriv)
        print_lobe("d_", &dl);
    free_weights(&ws);
    return 0;
}

/* ---- ltcir mapper-report ---- */
typedef struct report_job {
    ltc_mapper mlp, lut;
    unsigned n, limit_evals;
    int limit;
    double err[3][8][32]; /* mlp, lut, limit */
    double fres[2][8][32]; /* mlp, lut: max(|fresnel_a - A|, |fresnel_b - B|) against ltc_ggx_albedo_d (64 x 64) */
    ltc_arena *scratch;
    ltc_status st;
} report_job;

static void report_task(void *arg, size_t task, unsigned worker)
{
    report_job *j = (report_job *)arg;
    ltc_arena *a = &j->scratch[worker];
    unsigned ri = (unsigned)task, k;
    double r = report_r[ri], th[32];
    ltc__lobe_d init[32], fit[32];
    for (k = 0; k < 32; k++) {
        ltc__metric m;
        ltc_lobe_params l;
        ltc__lobe_d p;
        double fa, fb;
        ltc_arena_mark mk = ltc_arena_save(a);
        th[k] = 89.0 * k / 31.0 * PI_D / 180.0;
        if (ltc__metric_init(&m, a, th[k], r, j->n, 5000u + 100u * ri + k) != LTC_OK) {
            j->st = LTC_ERR_NOMEM;
            return;
        }
        ltc_ggx_albedo_d(ltc_ggx_alpha_d(r), cos(th[k]), 64, &fa, &fb);
        ltc_mapper_eval(&j->mlp, (float)th[k], (float)r, &l, NULL, NULL);
        p = to_d(&l);
        j->err[0][ri][k] = ltc__metric_eval(&m, &p, 0, NULL);
        j->fres[0][ri][k] = fmax(fabs(l.fresnel_a - fa), fabs(l.fresnel_b - fb));
        ltc_mapper_eval(&j->lut, (float)th[k], (float)r, &l, NULL, NULL);
        p = to_d(&l);
        init[k] = p;
        j->err[1][ri][k] = ltc__metric_eval(&m, &p, 0, NULL);
        j->fres[1][ri][k] = fmax(fabs(l.fresnel_a - fa), fabs(l.fresnel_b - fb));
        ltc_arena_rewind(a, mk);
    }
    if (j->limit) {
        /* the family's limit: Nelder-Mead on this metric (same samples) from the continuation start and from
         * the LUT's lobe, keeping the better */
        ltc_arena_mark mk = ltc_arena_save(a);
        if (ltc__fit_row(r, th, 32, j->n, 0, j->limit_evals, init, fit, NULL, a) != LTC_OK) {
            j->st = LTC_ERR_NOMEM;
            return;
        }
        ltc_arena_rewind(a, mk);
        for (k = 0; k < 32; k++) {
            ltc__metric m;
            ltc__metric_init(&m, a, th[k], r, j->n, 5000u + 100u * ri + k);
            j->err[2][ri][k] = ltc__metric_eval(&m, &fit[k], 0, NULL);
            ltc_arena_rewind(a, mk);
        }
    }
}

static void stats(const double *e, double *mean, double *mx)
{
    int k;
    *mean = 0.0;
    *mx = 0.0;
    for (k = 0; k < 32; k++) {
        *mean += e[k] / 32.0;
        *mx = e[k] > *mx ? e[k] : *mx;
    }
    *mean *= 100.0;
    *mx *= 100.0;
}

int cmd_mapper_report(int argc, char **argv)
{
    unsigned long threads = 0, n = 16384, evals = 1000;
    const char *wpath = NULL;
    int i, quiet = 0, verbose = 0, rc = 0;
    unsigned ri, k, w;
    weights_src ws;
    tool_port tp;
    tool_arena ta;
    report_job *j;
    ltc_error err;
    double t0;
    j = (report_job *)calloc(1, sizeof *j);
    if (!j)
        return 1;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--threads") && i + 1 < argc) {
            if (tool_parse_uint(argv[++i], 0, 256, &threads))
                return free(j), fprintf(stderr, "ltcir mapper-report: --threads takes 0..256\n"), 2;
        } else if (!strcmp(argv[i], "--samples") && i + 1 < argc) {
            if (tool_parse_uint(argv[++i], 2, 1ul << 22, &n) || n % 2)
                return free(j), fprintf(stderr, "ltcir mapper-report: --samples takes an even count\n"), 2;
        } else if (!strcmp(argv[i], "--weights") && i + 1 < argc) {
            wpath = argv[++i];
        } else if (!strcmp(argv[i], "--limit")) {
            j->limit = 1;
        } else if (!strcmp(argv[i], "--limit-evals") && i + 1 < argc) {
            if (tool_parse_uint(argv[++i], 20, 1000000, &evals))
                return free(j), fprintf(stderr, "ltcir mapper-report: --limit-evals takes 20..1e6\n"), 2;
        } else if (!strcmp(argv[i], "--verbose")) {
            verbose = 1;
        } else if (!strcmp(argv[i], "--quiet")) {
            quiet = 1;
        } else {
            fprintf(stderr, "usage: ltcir mapper-report [--samples N (16384)] [--weights FILE] [--limit "
                            "[--limit-evals N]] [--threads N] [--verbose]\n");
            free(j);
            return strcmp(argv[i], "--help") ? 2 : 0;
        }
    }
    j->n = (unsigned)(n / 2);
    j->limit_evals = (unsigned)evals;
    if (load_weights(&ws, wpath)) {
        free_weights(&ws);
        free(j);
        return 1;
    }
    if (ltc_mapper_init_mlp(&j->mlp, &ws.mlp, &err) != LTC_OK || ltc_mapper_init_lut(&j->lut, &err) != LTC_OK) {
        fprintf(stderr, "ltcir mapper-report: %s\n", err.message);
        free_weights(&ws);
        free(j);
        return 1;
    }
    if (tool_port_start(&tp, (unsigned)threads)) {
        free_weights(&ws);
        free(j);
        return 1;
    }
    w = ltc_port_workers(&tp.port);
    if (tool_arena_init(&ta, (size_t)w * (ltc__metric_bytes(j->n) + 128) + w * sizeof(ltc_arena) + 256)) {
        rc = 1;
        goto done;
    }
    ltc_arena_alloc_array(&ta.arena, w, sizeof(ltc_arena), 0, (void **)&j->scratch);
    for (k = 0; k < w; k++)
        ltc_arena_split(&ta.arena, ltc__metric_bytes(j->n) + 64, &j->scratch[k]);
    t0 = tool_seconds();
    {
        tool_progress pr;
        tool_progress_begin(&pr, j->limit ? "report + limit fits" : "report", 8, quiet);
        /* 8 independent rows, one task each (the fixed partition) */
        ltc_port_run(&tp.port, 8, report_task, j);
        tool_progress_update(&pr, 8);
        tool_progress_end(&pr);
    }
    if (j->st != LTC_OK) {
        fprintf(stderr, "ltcir mapper-report: scratch arena too small (internal error)\n");
        rc = 1;
        goto done;
    }
    printf("lobe error (%%): relative L2 of the cosine-weighted GGX lobe over the sphere, 32 angles in "
           "[0, 89] deg, %lu samples (half GGX VNDF, half LTC, mixture weights; docs/conventions.md, \"Metrics\")\n",
           n);
    printf("weights: %s; LUT: core/data/ltc_lut_data.c; %u workers, %.1f s\n", wpath ? wpath : "default (core/data)",
           w, tool_seconds() - t0);
    printf("%-5s | %7s %7s | %7s %7s | %8s |", "r", "MLP", "max", "LUT", "max", "MLP-LUT");
    if (j->limit)
        printf(" %7s %7s |", "limit", "max");
    printf(" %9s %9s %9s | %8s\n", "pub.LUT", "pub.limit", "target", "seed T1");
    for (ri = 0; ri < 8; ri++) {
        double a, am, b, bm, c, cm;
        stats(j->err[0][ri], &a, &am);
        stats(j->err[1][ri], &b, &bm);
        printf("%-5.2f | %7.3f %7.2f | %7.3f %7.2f | %+8.3f |", report_r[ri], a, am, b, bm, a - b);
        if (j->limit) {
            stats(j->err[2][ri], &c, &cm);
            printf(" %7.3f %7.2f |", c, cm);
        }
        printf(" %9.2f %9.2f %9.2f |", pub_lut[ri], pub_limit[ri], 1.15 * pub_limit[ri] + 0.05);
        if (seed_t1[ri] >= 0.0)
            printf(" %8.2f\n", seed_t1[ri]);
        else
            printf(" %8s\n", "-");
    }
    printf("Fresnel terms: max over the angles of max(|fresnel_a - A|, |fresnel_b - B|), A and B by 64 x 64 "
           "stratified VNDF samples (ltc_ggx_albedo_d)\n");
    printf("%-5s | %9s %9s\n", "r", "MLP", "LUT");
    for (ri = 0; ri < 8; ri++) {
        double fm = 0.0, fl = 0.0;
        for (k = 0; k < 32; k++) {
            fm = fmax(fm, j->fres[0][ri][k]);
            fl = fmax(fl, j->fres[1][ri][k]);
        }
        printf("%-5.2f | %9.2e %9.2e\n", report_r[ri], fm, fl);
    }
    if (verbose)
        for (ri = 0; ri < 8; ri++)
            for (k = 0; k < 32; k++) {
                printf("state r %.2f theta %5.2f  mlp %8.4f  lut %8.4f", report_r[ri], 89.0 * k / 31.0,
                       100 * j->err[0][ri][k], 100 * j->err[1][ri][k]);
                if (j->limit)
                    printf("  limit %8.4f", 100 * j->err[2][ri][k]);
                printf("\n");
            }
    printf("seed T1: the LTC-IR paper's Table 1 on its own (unpublished) metric, roughness 0.05..0.4\n");
    printf("peak_arena_bytes %zu\n", ltc_arena_high_water(&ta.arena));
    tool_arena_free(&ta);
done:
    tool_port_stop(&tp);
    free_weights(&ws);
    free(j);
    return rc;
}

/* ---- ltcir fit-lut ---- */
typedef struct lut_job {
    unsigned n, evals;
    float *table;
    double *err;
    ltc_arena *scratch;
    unsigned row0;
    ltc_status st;
} lut_job;

static void lut_task(void *arg, size_t task, unsigned worker)
{
    lut_job *j = (lut_job *)arg;
    unsigned ir = j->row0 + (unsigned)task, k;
    double r = (double)ir / (LTC_LUT_SIZE - 1), th[LTC_LUT_SIZE], err[LTC_LUT_SIZE];
    ltc__lobe_d fit[LTC_LUT_SIZE];
    ltc_arena *a = &j->scratch[worker];
    for (k = 0; k < LTC_LUT_SIZE; k++) {
        double u = (double)k / (LTC_LUT_SIZE - 1), c = 1.0 - u * u, t = acos(c);
        th[k] = t < LTC_MAPPER_THETA_MAX_D ? t : LTC_MAPPER_THETA_MAX_D;
    }
    ltc_arena_reset(a);
    if (ltc__fit_row(r, th, LTC_LUT_SIZE, j->n, 77u + 1000u * ir, j->evals, NULL, fit, err, a) != LTC_OK) {
        j->st = LTC_ERR_NOMEM;
        return;
    }
    for (k = 0; k < LTC_LUT_SIZE; k++) {
        double M[9], Mi[9], A, B, s;
        float *o = j->table + ((size_t)ir * LTC_LUT_SIZE + k) * LTC_LUT_CHANNELS;
        ltc__lobe_matrix_d(&fit[k], M, Mi);
        s = 1.0 / Mi[4]; /* normalise M^-1[1][1] = 1 (D is scale-invariant) */
        o[0] = (float)(Mi[0] * s);
        o[1] = (float)(Mi[6] * s);
        o[2] = (float)(Mi[2] * s);
        o[3] = (float)(Mi[8] * s);
        o[4] = (float)fit[k].amp;
        ltc_ggx_albedo_d(ltc_ggx_alpha_d(r), cos(th[k]), 64, &A, &B);
        o[5] = (float)A;
        o[6] = (float)B;
        j->err[ir * LTC_LUT_SIZE + k] = err[k];
    }
}

int cmd_fit_lut(int argc, char **argv)
{
    unsigned long threads = 0, n = 2048, evals = 300;
    const char *out_c = NULL;
    int i, quiet = 0, rc = 0;
    unsigned w, k, row;
    tool_port tp;
    tool_arena ta;
    lut_job j;
    tool_progress pr;
    text t = {0, 0, 0};
    double t0, mean = 0.0;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--threads") && i + 1 < argc) {
            if (tool_parse_uint(argv[++i], 0, 256, &threads))
                return fprintf(stderr, "ltcir fit-lut: --threads takes 0..256\n"), 2;
        } else if (!strcmp(argv[i], "--samples") && i + 1 < argc) {
            if (tool_parse_uint(argv[++i], 2, 1ul << 20, &n) || n % 2)
                return fprintf(stderr, "ltcir fit-lut: --samples takes an even count\n"), 2;
        } else if (!strcmp(argv[i], "--evals") && i + 1 < argc) {
            if (tool_parse_uint(argv[++i], 20, 100000, &evals))
                return fprintf(stderr, "ltcir fit-lut: --evals takes 20..100000\n"), 2;
        } else if (!strcmp(argv[i], "--out-c") && i + 1 < argc) {
            out_c = argv[++i];
        } else if (!strcmp(argv[i], "--quiet")) {
            quiet = 1;
        } else {
            fprintf(stderr, "usage: ltcir fit-lut [--samples N (2048)] [--evals N (300)] [--out-c FILE] [--threads N]\n");
            return strcmp(argv[i], "--help") ? 2 : 0;
        }
    }
    if (tool_port_start(&tp, (unsigned)threads))
        return 1;
    w = ltc_port_workers(&tp.port);
    j.n = (unsigned)(n / 2);
    j.evals = (unsigned)evals;
    j.st = LTC_OK;
    j.table = (float *)malloc(sizeof(float) * LTC_LUT_SIZE * LTC_LUT_SIZE * LTC_LUT_CHANNELS);
    j.err = (double *)malloc(sizeof(double) * LTC_LUT_SIZE * LTC_LUT_SIZE);
    if (!j.table || !j.err || tool_arena_init(&ta, (size_t)w * (ltc__metric_bytes(j.n) + 128) + 4096)) {
        rc = 1;
        goto done;
    }
    ltc_arena_alloc_array(&ta.arena, w, sizeof(ltc_arena), 0, (void **)&j.scratch);
    for (k = 0; k < w; k++)
        ltc_arena_split(&ta.arena, ltc__metric_bytes(j.n) + 64, &j.scratch[k]);
    t0 = tool_seconds();
    tool_progress_begin(&pr, "fit-lut", LTC_LUT_SIZE, quiet);
    for (row = 0; row < LTC_LUT_SIZE; row += 8) { /* rounds of 8 rows; each row is one task */
        j.row0 = row;
        ltc_port_run(&tp.port, 8, lut_task, &j);
        tool_progress_update(&pr, row + 8);
    }
    tool_progress_end(&pr);
    if (j.st != LTC_OK) {
        fprintf(stderr, "ltcir fit-lut: scratch arena too small (internal error)\n");
        rc = 1;
        goto done;
    }
    for (k = 0; k < LTC_LUT_SIZE * LTC_LUT_SIZE; k++)
        mean += j.err[k] / (LTC_LUT_SIZE * LTC_LUT_SIZE);
    printf("fit-lut: %d x %d cells, %lu samples, %lu evaluations, %u workers, %.1f s, mean fit error %.3f %%\n",
           LTC_LUT_SIZE, LTC_LUT_SIZE, n, evals, w, tool_seconds() - t0, 100.0 * mean);
    printf("peak_arena_bytes %zu\n", ltc_arena_high_water(&ta.arena));
    if (out_c) {
        tprintf(&t, "/* core/data/ltc_lut_data.c -- GENERATED, do not edit. Regenerate with\n"
                    " *     ltcir fit-lut --samples %lu --evals %lu --out-c core/data/ltc_lut_data.c\n"
                    " * The classic 64 x 64 LTC table: [roughness i/63][u j/63, cos theta = 1 - u^2 (theta <= 89.5 "
                    "deg)][7]:\n * packed M^-1 {a, b, c, d} (ltcir/ltc.h), amplitude, fresnel_a, fresnel_b. */\n",
                n, evals);
        tprintf(&t, "#include \"../mapper_internal.h\"\n\nconst float ltc__lut_data[LTC_LUT_SIZE * LTC_LUT_SIZE * "
                    "LTC_LUT_CHANNELS] = {\n");
        for (k = 0; k < LTC_LUT_SIZE * LTC_LUT_SIZE; k++) {
            unsigned c;
            tprintf(&t, "   ");
            for (c = 0; c < LTC_LUT_CHANNELS; c++)
                tprintf(&t, " %.8ef,", (double)j.table[k * LTC_LUT_CHANNELS + c]);
            tprintf(&t, "\n");
        }
        tprintf(&t, "};\n");
        rc = write_atomic(out_c, t.s, t.n);
        if (!rc)
            printf("wrote %s\n", out_c);
    }
    tool_arena_free(&ta);
done:
    free(t.s);
    free(j.table);
    free(j.err);
    tool_port_stop(&tp);
    return rc;
}

/* ---- ltcir fit-mapper ---- */
int cmd_fit_mapper(int argc, char **argv)
{
    unsigned long threads = 0, seed = 1, reg = 40000, lobe = 1500, hidden = 56, rows = 40, cols = 32, ls = 128;
    const char *out = NULL, *out_c = NULL;
    int i, quiet = 0, rc = 0;
    unsigned w, row, k, e;
    tool_port tp;
    tool_arena ta;
    ltc__train_cfg cfg;
    ltc__trainer *tr;
    tool_progress pr;
    double t0, t_fit, t_reg, t_lobe, loss = 0.0, loss0 = 0.0, lobe_lr = 1e-3;
    ltc__train_cfg_default(&cfg);
    for (i = 1; i < argc; i++) {
        unsigned long *dst = NULL, lo = 0, hi = 0;
        if (!strcmp(argv[i], "--threads")) { dst = &threads; lo = 0; hi = 256; }
        else if (!strcmp(argv[i], "--seed")) { dst = &seed; lo = 0; hi = 0xFFFFFFFFul; }
        else if (!strcmp(argv[i], "--distill-epochs")) { dst = &reg; lo = 0; hi = 10000000; }
        else if (!strcmp(argv[i], "--lobe-epochs")) { dst = &lobe; lo = 0; hi = 1000000; }
        else if (!strcmp(argv[i], "--hidden")) { dst = &hidden; lo = 1; hi = LTC_MLP_MAX_WIDTH; }
        else if (!strcmp(argv[i], "--rows")) { dst = &rows; lo = 2; hi = 1024; }
        else if (!strcmp(argv[i], "--cols")) { dst = &cols; lo = 2; hi = 1024; }
        else if (!strcmp(argv[i], "--lobe-samples")) { dst = &ls; lo = 1; hi = 1u << 16; }
        if (dst && i + 1 < argc) {
            if (tool_parse_uint(argv[++i], lo, hi, dst))
                return fprintf(stderr, "ltcir fit-mapper: %s takes %lu..%lu\n", argv[i - 1], lo, hi), 2;
        } else if (!strcmp(argv[i], "--lw-offset") && i + 1 < argc) {
            if (tool_parse_floats(argv[++i], &cfg.lw_offset, 1) || !(cfg.lw_offset >= 0.0))
                return fprintf(stderr, "ltcir fit-mapper: --lw-offset takes a number >= 0\n"), 2;
        } else if (!strcmp(argv[i], "--batches") && i + 1 < argc) {
            unsigned long nb;
            if (tool_parse_uint(argv[++i], 1, 1024, &nb))
                return fprintf(stderr, "ltcir fit-mapper: --batches takes 1..1024\n"), 2;
            cfg.batches = (unsigned)nb;
        } else if (!strcmp(argv[i], "--lobe-batches") && i + 1 < argc) {
            unsigned long nb;
            if (tool_parse_uint(argv[++i], 1, 1024, &nb))
                return fprintf(stderr, "ltcir fit-mapper: --lobe-batches takes 1..1024\n"), 2;
            cfg.lobe_batches = (unsigned)nb;
        } else if (!strcmp(argv[i], "--lobe-lr") && i + 1 < argc) {
            if (tool_parse_floats(argv[++i], &lobe_lr, 1) || !(lobe_lr > 0.0))
                return fprintf(stderr, "ltcir fit-mapper: --lobe-lr takes a positive number\n"), 2;
        } else if (!strcmp(argv[i], "--fresnel-weight") && i + 1 < argc) {
            if (tool_parse_floats(argv[++i], &cfg.fresnel_weight, 1) || !(cfg.fresnel_weight >= 0.0))
                return fprintf(stderr, "ltcir fit-mapper: --fresnel-weight takes a number >= 0\n"), 2;
        } else if (!strcmp(argv[i], "--fixed-states")) {
            cfg.jitter = 0;
        } else if (!strcmp(argv[i], "--lr") && i + 1 < argc) {
            if (tool_parse_floats(argv[++i], &cfg.lr, 1) || !(cfg.lr > 0.0))
                return fprintf(stderr, "ltcir fit-mapper: --lr takes a positive number\n"), 2;
        } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
            out = argv[++i];
        } else if (!strcmp(argv[i], "--out-c") && i + 1 < argc) {
            out_c = argv[++i];
        } else if (!strcmp(argv[i], "--quiet")) {
            quiet = 1;
        } else {
            fprintf(stderr, "usage: ltcir fit-mapper [--seed N (1)] [--out FILE.ltcmlp] [--out-c FILE.c] [--threads N]\n"
                            "       [--distill-epochs N (%lu)] [--batches N (%u)] [--lr X (%g)] [--lobe-epochs N (%lu)]\n"
                            "       [--lobe-lr X (%g)] [--lobe-batches N (%u)] [--lobe-samples N (%lu)] [--hidden N (%lu)]\n"
                            "       [--rows N (%lu)] [--cols N (%lu)]"
                            " [--fresnel-weight X (%g)] [--lw-offset X (0: unweighted)] [--fixed-states]\n",
                    reg, cfg.batches, cfg.lr, lobe, lobe_lr, cfg.lobe_batches, ls, hidden, rows, cols,
                    cfg.fresnel_weight);
            return strcmp(argv[i], "--help") ? 2 : 0;
        }
    }
    cfg.seed = seed;
    cfg.hidden = (unsigned)hidden;
    cfg.rows = (unsigned)rows;
    cfg.cols = (unsigned)cols;
    cfg.lobe_samples = (unsigned)ls;
    if (tool_port_start(&tp, (unsigned)threads))
        return 1;
    w = ltc_port_workers(&tp.port);
    if (tool_arena_init(&ta, ltc__train_bytes(&cfg, w) + LTC_ARENA_BASE_ALIGN)) {
        tool_port_stop(&tp);
        return 1;
    }
    if (ltc__train_init(&tr, &cfg, w, &ta.arena) != LTC_OK) {
        fprintf(stderr, "ltcir fit-mapper: trainer sizing is wrong (internal error)\n");
        rc = 1;
        goto done;
    }
    t0 = tool_seconds();
    tool_progress_begin(&pr, "per-state fits", cfg.rows, quiet);
    for (row = 0; row < cfg.rows; row += 4) {
        if (ltc__train_fit_rows(tr, &tp.port, row, row + 4) != LTC_OK) {
            fprintf(stderr, "ltcir fit-mapper: per-state fits failed\n");
            rc = 1;
            goto done;
        }
        tool_progress_update(&pr, row + 4 < cfg.rows ? row + 4 : cfg.rows);
    }
    tool_progress_end(&pr);
    ltc__train_prepare(tr, &tp.port);
    t_fit = tool_seconds() - t0;
    t0 = tool_seconds();
    tool_progress_begin(&pr, "distillation", reg, quiet);
    loss0 = ltc__train_loss(tr, &tp.port, 0);
    for (e = 0; e < reg; e++) {
        double lr = cfg.lr * (0.01 + 0.99 * 0.5 * (1.0 + cos(PI_D * e / reg)));
        loss = ltc__train_step(tr, &tp.port, 0, lr);
        if (e % 200 == 0)
            tool_progress_update(&pr, e);
    }
    tool_progress_end(&pr);
    t_reg = tool_seconds() - t0;
    printf("distillation: loss %.6g -> %.6g in %lu steps of %u-state mini-batches (%.1f s)\n", loss0,
           reg ? ltc__train_loss(tr, &tp.port, 0) : loss0, reg, (cfg.rows * cfg.cols + cfg.batches - 1) / cfg.batches,
           t_reg);
    t0 = tool_seconds();
    tool_progress_begin(&pr, "lobe loss", lobe, quiet);
    loss0 = ltc__train_loss(tr, &tp.port, 1);
    for (e = 0; e < lobe; e++) {
        double lr = lobe_lr * (0.01 + 0.99 * 0.5 * (1.0 + cos(PI_D * e / lobe)));
        loss = ltc__train_step(tr, &tp.port, 1, lr);
        if (e % 25 == 0)
            tool_progress_update(&pr, e);
    }
    tool_progress_end(&pr);
    t_lobe = tool_seconds() - t0;
    loss = ltc__train_loss(tr, &tp.port, 1);
    printf("lobe loss: %.6g -> %.6g in %lu epochs (%.1f s); per-state fit limit on the training grid %.4f\n", loss0,
           loss, lobe, t_lobe, ltc__train_fit_error(tr));
    printf("fit-mapper: seed %lu, %u workers, per-state fits %.1f s, total %.1f s, peak_arena_bytes %zu\n", seed, w,
           t_fit, t_fit + t_reg + t_lobe, ltc_arena_high_water(&ta.arena));
    {
        unsigned width[6];
        size_t np = ltc__train_param_count(tr), q, off = 0;
        const double *p = ltc__train_params(tr);
        float *pf = (float *)malloc(np * sizeof(float));
        ltc_mlp mlp;
        if (!pf) {
            rc = 1;
            goto done;
        }
        for (q = 0; q < np; q++)
            pf[q] = (float)p[q];
        ltc__train_widths(tr, width);
        for (k = 0; k < 6; k++)
            mlp.width[k] = width[k];
        for (k = 0; k < 5; k++) {
            mlp.w[k] = pf + off;
            off += (size_t)width[k] * width[k + 1];
            mlp.b[k] = pf + off;
            off += width[k + 1];
        }
        if (out) {
            size_t sz = ltc_mlp_file_bytes(&mlp), wr;
            void *buf = malloc(sz);
            ltc_error err;
            if (!buf || ltc_mlp_write(&mlp, buf, sz, &wr, &err) != LTC_OK || write_atomic(out, buf, wr))
                rc = 1;
            else
                printf("wrote %s (%zu bytes, %zu parameters)\n", out, wr, np);
            free(buf);
        }
        if (out_c) {
            text t = {0, 0, 0};
            tprintf(&t, "/* core/data/ltc_mlp_default.c -- GENERATED, do not edit. The default LTC mapper weights, "
                        "regenerate with\n *     ltcir fit-mapper --seed %lu --out-c core/data/ltc_mlp_default.c\n"
                        " * (hidden %lu, rows %lu, cols %lu, %lu distillation steps in %u mini-batches, %lu lobe epochs "
                        "with %lu + %lu samples; final lobe loss %.6g). */\n#include \"../mapper_internal.h\"\n\n",
                    seed, hidden, rows, cols, reg, cfg.batches, lobe, ls, ls, loss);
            tprintf(&t, "const unsigned ltc__mlp_default_width[LTC_MLP_LAYERS + 1] = {%u, %u, %u, %u, %u, %u};\n\n",
                    width[0], width[1], width[2], width[3], width[4], width[5]);
            tprintf(&t, "/* %zu parameters: layer by layer, W (row-major, out x in) then b */\n"
                        "const float ltc__mlp_default_params[%zu] = {", np, np);
            for (q = 0; q < np; q++)
                tprintf(&t, "%s%.8ef,", q % 6 ? " " : "\n    ", (double)pf[q]);
            tprintf(&t, "\n};\n");
            if (write_atomic(out_c, t.s, t.n))
                rc = 1;
            else
                printf("wrote %s\n", out_c);
            free(t.s);
        }
        free(pf);
    }
done:
    tool_arena_free(&ta);
    tool_port_stop(&tp);
    return rc;
}
