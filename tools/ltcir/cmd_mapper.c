/* ltcir mapper, mapper-report, fit-lut, fit-mapper -- the LTC mapper: evaluate one state, report
 * the lobe error (docs/conventions.md) of the MLP and the LUT side by side, regenerate the classic LUT, train the MLP.
 * See docs/mapper.md. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "../common/tool_args.h"
#include "../common/tool_outputs.h"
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
/* the file's bytes, or NULL with errno set */
static void *read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    long n;
    void *buf;
    int e;
    if (!f)
        return NULL;
    errno = 0;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        e = errno ? errno : EIO;
        fclose(f);
        errno = e;
        return NULL;
    }
    buf = malloc((size_t)n + 1);
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        e = !buf ? ENOMEM : ferror(f) && errno ? errno : EIO;
        free(buf);
        fclose(f);
        errno = e;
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

static int load_weights(const char *prog, weights_src *w, const char *path)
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
        return fprintf(stderr, "%s: %s: cannot read: %s\n", prog, path, strerror(errno)), 1;
    if (tool_arena_init(&w->ta, ltc_mlp_read_bytes(size) + LTC_ARENA_BASE_ALIGN))
        return 1;
    w->loaded = 1;
    if (ltc_mlp_read(&w->mlp, w->file, size, &w->ta.arena, &err) != LTC_OK)
        return fprintf(stderr, "%s: %s: %s: %s\n", prog, path, ltc_status_str(err.status), err.message), 1;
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
    int use_lut = 0, use_mlp = 0, deriv = 0, i, k;
    weights_src ws;
    ltc_mapper m;
    ltc_lobe_params l, dl;
    ltc_error err;
    float M[9];
    char name[16];
    tool_opt opts[] = {
        TOOL_OPTION("--theta", "DEG", TOOL_OPT_REAL, 1 ? &theta : (double *)0, 0.0, 90.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "incidence angle in degrees; above 89.5 clamped to 89.5, the mapper's domain"),
        TOOL_OPTION("--roughness", "R", TOOL_OPT_REAL, 1 ? &rough : (double *)0, 0.0, 1.0, 0u, TOOL_OPT_REQUIRED, 0,
                    "perceptual roughness"),
        TOOL_FLAG_IN(1, "--mlp", &use_mlp, "the MLP mapper (the default)"),
        TOOL_FLAG_IN(1, "--lut", &use_lut, "the classic 64x64 LUT"),
        TOOL_STRING("--weights", "FILE", &wpath,
                    "MLP weights, an .ltcmlp file as ltcir fit-mapper writes (else the built-in)"),
        TOOL_FLAG("--derivatives", &deriv, "also print the derivatives by roughness, d_<name>"),
    };
    tool_cmd cmd = TOOL_CMD("ltcir mapper",
                            "The LTC lobe of one state: theta_t, amplitude, m11, m22, m31, fresnel_a, fresnel_b and "
                            "the matrix M_ij, one `name value` a line.",
                            opts);
    i = tool_args_parse(&cmd, argc, argv);
    if (i != TOOL_ARGS_RUN)
        return i;
    if (use_lut && wpath)
        return tool_usage_error(&cmd, "--weights and --lut cannot be used together: the weights are the MLP's");
    if (theta > LTC_MAPPER_THETA_MAX_D * 180.0 / PI_D) /* ltc_mapper_eval clamps it */
        tool_note(cmd.prog, "--theta %g clamped to %g (the mapper's domain)", theta,
                  LTC_MAPPER_THETA_MAX_D * 180.0 / PI_D);
    if (load_weights(cmd.prog, &ws, wpath))
        return free_weights(&ws), 1;
    if ((use_lut ? ltc_mapper_init_lut(&m, &err) : ltc_mapper_init_mlp(&m, &ws.mlp, &err)) != LTC_OK ||
        ltc_mapper_eval(&m, (float)(theta * PI_D / 180.0), (float)rough, &l, &dl, &err) != LTC_OK) {
        fprintf(stderr, "%s: %s\n", cmd.prog, err.message);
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
    int i, quiet = 0, verbose = 0, limit = 0, rc = 0;
    unsigned ri, k, w;
    weights_src ws;
    tool_port tp;
    tool_arena ta;
    report_job *j;
    ltc_error err;
    double t0;
    tool_opt opts[] = {
        TOOL_OPTION("--samples", "N", TOOL_OPT_UINT, 1 ? &n : (unsigned long *)0, 2.0, 4194304.0, 0u, TOOL_OPT_EVEN,
                    0, "samples per state (half GGX VNDF, half LTC)"),
        TOOL_STRING("--weights", "FILE", &wpath, "MLP weights (.ltcmlp; else the built-in)"),
        TOOL_FLAG("--limit", &limit, "also fit each state on the same metric (the family's limit; slow)"),
        TOOL_UINT("--limit-evals", "N", &evals, 20, 1000000, "Nelder-Mead evaluations per state of --limit"),
        TOOL_THREADS(&threads),
        TOOL_FLAG("--verbose", &verbose, "also print every state's error"),
        TOOL_FLAG("--quiet", &quiet, "no progress bar"),
    };
    tool_cmd cmd = TOOL_CMD("ltcir mapper-report",
                            "The lobe error (docs/conventions.md, \"Metrics\") of the MLP and the LUT mappers side by side (8 roughness "
                            "rows x 32 angles), against the published LUT and limit figures, and the Fresnel terms' "
                            "error.",
                            opts);
    i = tool_args_parse(&cmd, argc, argv);
    if (i != TOOL_ARGS_RUN)
        return i;
    if (tool_args_given(&cmd, "--limit-evals") && !limit)
        return tool_usage_error(&cmd, "--limit-evals needs --limit");
    j = (report_job *)calloc(1, sizeof *j);
    if (!j)
        return fprintf(stderr, "%s: out of memory\n", cmd.prog), 1;
    j->limit = limit;
    j->n = (unsigned)(n / 2);
    j->limit_evals = (unsigned)evals;
    if (load_weights(cmd.prog, &ws, wpath)) {
        free_weights(&ws);
        free(j);
        return 1;
    }
    if (ltc_mapper_init_mlp(&j->mlp, &ws.mlp, &err) != LTC_OK || ltc_mapper_init_lut(&j->lut, &err) != LTC_OK) {
        fprintf(stderr, "%s: %s\n", cmd.prog, err.message);
        free_weights(&ws);
        free(j);
        return 1;
    }
    if (tool_port_start(&tp, tool_threads(cmd.prog, threads))) {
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
    int i, quiet = 0, force = 0, rc = 0;
    unsigned w, k, row;
    tool_port tp;
    tool_arena ta;
    tool_outputs outs;
    lut_job j;
    tool_progress pr;
    text t = {0, 0, 0};
    double t0, mean = 0.0;
    tool_opt opts[] = {
        TOOL_OPTION("--samples", "N", TOOL_OPT_UINT, 1 ? &n : (unsigned long *)0, 2.0, 1048576.0, 0u, TOOL_OPT_EVEN,
                    0, "samples per cell's metric"),
        TOOL_UINT("--evals", "N", &evals, 20, 100000, "Nelder-Mead evaluations per cell"),
        TOOL_STRING("--out-c", "FILE", &out_c, "write the table as C source (core/data/ltc_lut_data.c)"),
        TOOL_FLAG("--force", &force, "--out-c may replace a file ltcir did not write"),
        TOOL_THREADS(&threads),
        TOOL_FLAG("--quiet", &quiet, "no progress bar"),
    };
    tool_cmd cmd = TOOL_CMD("ltcir fit-lut",
                            "Regenerates the classic 64 x 64 LTC table (a Nelder-Mead fit per cell) and prints the "
                            "mean fit error; --out-c writes it as the C source core/data/ltc_lut_data.c is.",
                            opts);
    i = tool_args_parse(&cmd, argc, argv);
    if (i != TOOL_ARGS_RUN)
        return i;
    tool_outputs_init(&outs, cmd.prog, force);
    if (out_c && tool_outputs_claim(&outs, out_c, "--out-c")) /* before the work */
        return 1;
    if (tool_port_start(&tp, tool_threads(cmd.prog, threads))) {
        tool_outputs_free(&outs);
        return 1;
    }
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
        rc = tool_outputs_write_bytes(&outs, out_c, "--out-c", t.s, t.n);
        if (!rc)
            printf("wrote %s\n", out_c);
    }
    tool_arena_free(&ta);
done:
    free(t.s);
    free(j.table);
    free(j.err);
    tool_port_stop(&tp);
    tool_outputs_free(&outs);
    return rc;
}

/* ---- ltcir fit-mapper ---- */
int cmd_fit_mapper(int argc, char **argv)
{
    unsigned long threads = 0, seed = 1, reg = 40000, lobe = 1500, hidden = 56, rows = 40, cols = 32, ls = 128;
    unsigned long batches, lobe_batches;
    const char *out = NULL, *out_c = NULL;
    int i, quiet = 0, fixed = 0, force = 0, rc = 0;
    unsigned w, row, k, e;
    tool_port tp;
    tool_arena ta;
    tool_outputs outs;
    ltc__train_cfg cfg;
    ltc__trainer *tr;
    tool_progress pr;
    double t0, t_fit, t_reg, t_lobe, loss = 0.0, loss0 = 0.0, lobe_lr = 1e-3;
    tool_opt opts[] = {
        TOOL_UINT("--seed", "N", &seed, 0, 4294967295.0, "weight initialisation and sample jitter"),
        TOOL_STRING("--out", "FILE.ltcmlp", &out,
                    "write the weights to this .ltcmlp file, as ltcir mapper reads them"),
        TOOL_STRING("--out-c", "FILE.c", &out_c, "write the weights as C source (core/data/ltc_mlp_default.c)"),
        TOOL_FLAG("--force", &force, "--out and --out-c may replace files ltcir did not write"),
        TOOL_THREADS(&threads),
        TOOL_UINT("--distill-epochs", "N", &reg, 0, 10000000, "distillation steps (phase 0)"),
        TOOL_UINT("--batches", "N", &batches, 1, 1024, "distillation mini-batches per pass over the states"),
        TOOL_REAL_ABOVE("--lr", "X", &cfg.lr, 0.0, "distillation Adam step size (cosine-decayed)"),
        TOOL_UINT("--lobe-epochs", "N", &lobe, 0, 1000000, "lobe-loss epochs (phase 1)"),
        TOOL_REAL_ABOVE("--lobe-lr", "X", &lobe_lr, 0.0, "lobe-loss Adam step size (cosine-decayed)"),
        TOOL_UINT("--lobe-batches", "N", &lobe_batches, 1, 1024, "lobe-loss mini-batches per epoch"),
        TOOL_UINT("--lobe-samples", "N", &ls, 1, 65536, "lobe-loss samples per half and state"),
        TOOL_UINT("--hidden", "N", &hidden, 1, LTC_MLP_MAX_WIDTH, "width of the four hidden layers"),
        TOOL_UINT("--rows", "N", &rows, 2, 1024, "training states: roughness values"),
        TOOL_UINT("--cols", "N", &cols, 2, 1024, "training states: incidence angles"),
        TOOL_REAL("--fresnel-weight", "X", &cfg.fresnel_weight, 0.0, HUGE_VAL,
                  "weight of the Fresnel terms' squared error in the lobe loss"),
        TOOL_REAL("--lw-offset", "X", &cfg.lw_offset, 0.0, HUGE_VAL,
                  "> 0: state weights 1 / (per-state limit + X); 0: unweighted"),
        TOOL_FLAG("--fixed-states", &fixed, "lobe loss on the grid states and one fixed sample set (no jitter)"),
        TOOL_FLAG("--quiet", &quiet, "no progress bar"),
    };
    tool_cmd cmd = TOOL_CMD("ltcir fit-mapper",
                            "Trains the LTC mapper MLP: per-state Nelder-Mead fits on a rows x cols grid, "
                            "distillation of the fits, then the lobe loss (the metric of docs/conventions.md). `ltcir fit-mapper "
                            "--seed 1 --out-c core/data/ltc_mlp_default.c` regenerates the committed weights.",
                            opts);
    ltc__train_cfg_default(&cfg);
    batches = cfg.batches;
    lobe_batches = cfg.lobe_batches;
    i = tool_args_parse(&cmd, argc, argv);
    if (i != TOOL_ARGS_RUN)
        return i;
    tool_outputs_init(&outs, cmd.prog, force);
    if ((out && tool_outputs_claim(&outs, out, "--out")) || (out_c && tool_outputs_claim(&outs, out_c, "--out-c")))
        return 1; /* before the work */
    cfg.batches = (unsigned)batches;
    cfg.lobe_batches = (unsigned)lobe_batches;
    cfg.jitter = !fixed;
    cfg.seed = seed;
    cfg.hidden = (unsigned)hidden;
    cfg.rows = (unsigned)rows;
    cfg.cols = (unsigned)cols;
    cfg.lobe_samples = (unsigned)ls;
    if (tool_port_start(&tp, tool_threads(cmd.prog, threads))) {
        tool_outputs_free(&outs);
        return 1;
    }
    w = ltc_port_workers(&tp.port);
    if (tool_arena_init(&ta, ltc__train_bytes(&cfg, w) + LTC_ARENA_BASE_ALIGN)) {
        tool_port_stop(&tp);
        tool_outputs_free(&outs);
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
            if (!buf || ltc_mlp_write(&mlp, buf, sz, &wr, &err) != LTC_OK) {
                fprintf(stderr, "%s: %s: %s\n", cmd.prog, out, buf ? err.message : "out of memory");
                rc = 1;
            } else if (tool_outputs_write_bytes(&outs, out, "--out", buf, wr)) {
                rc = 1;
            } else {
                printf("wrote %s (%zu bytes, %zu parameters)\n", out, wr, np);
            }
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
            if (tool_outputs_write_bytes(&outs, out_c, "--out-c", t.s, t.n))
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
    tool_outputs_free(&outs);
    return rc;
}
