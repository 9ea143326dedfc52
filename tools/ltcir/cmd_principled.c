/* ltcir fit-principled -- the table of Blender's Principled BSDF v1 lobes (core/data/ltc_principled_data.c):
 * per cell of the mapper LUT's geometry (ltcir/lut.h) the LTC fitted to Principled's Burley diffuse lobe
 * (core/ref/fit_principled_ref.h, the lobe metric of docs/conventions.md), its albedo, and the specular lobe's
 * Fresnel terms under Principled's separable Smith and dielectric Fresnel. Prints the fit's error per
 * roughness and, with --report, how well the mapper's GGX lobe shape serves Principled's specular lobe. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../common/tool.h"
#include "commands.h"
#include "ltcir/ltcir.h"
#include "ref/fit_principled_ref.h"
#include "tool_args.h"
#include "tool_outputs.h"

#define PROG "ltcir fit-principled"
#define DEG_TO_RAD (3.14159265358979323846 / 180.0)
#define N1 (LTC_LUT_SIZE - 1)

typedef struct principled_job {
    unsigned n, evals;
    float *table;     /* LTC_LUT_SIZE^2 x LTC_LUT_CHANNELS */
    double *err;      /* per cell */
    ltc_arena *scratch;
    unsigned row0;
    ltc_status st;
} principled_job;

static double cell_theta(unsigned k)
{
    double u = (double)k / N1, t = acos(1.0 - u * u);
    return t < LTC_MAPPER_THETA_MAX_D ? t : LTC_MAPPER_THETA_MAX_D;
}

static void row_task(void *arg, size_t task, unsigned worker)
{
    principled_job *j = (principled_job *)arg;
    unsigned ir = j->row0 + (unsigned)task, k;
    double r = (double)ir / N1;
    ltc__lobe_d lobe;
    ltc_arena *a = &j->scratch[worker];
    lobe.theta_t = 0.0;
    lobe.m11 = lobe.m22 = 1.0; /* the cosine lobe */
    lobe.m31 = 0.0;
    lobe.amp = 1.0;
    ltc_arena_reset(a);
    for (k = 0; k < LTC_LUT_SIZE; k++) {
        double M[9], Mi[9], s, e, albedo, fa, fb;
        float *o = j->table + ((size_t)ir * LTC_LUT_SIZE + k) * LTC_LUT_CHANNELS;
        if (ltc__principled_cell(cell_theta(k), r, j->n, 991u + 1000u * ir + k, j->evals, &lobe, &e, &albedo, &fa,
                                 &fb, a) != LTC_OK) {
            j->st = LTC_ERR_NOMEM;
            return;
        }
        ltc__lobe_matrix_d(&lobe, M, Mi);
        s = 1.0 / Mi[4]; /* M^-1[1][1] = 1: the LUT's packed inverse (D is scale-invariant) */
        o[0] = (float)(Mi[0] * s);
        o[1] = (float)(Mi[6] * s);
        o[2] = (float)(Mi[2] * s);
        o[3] = (float)(Mi[8] * s);
        o[4] = (float)albedo;
        o[5] = (float)fa;
        o[6] = (float)fb;
        j->err[ir * LTC_LUT_SIZE + k] = e;
        lobe.amp = 1.0;
    }
}

/* the GGX mapper's lobe against Principled's specular lobe (separable Smith) at report states, beside the best
 * single LTC there */
static void report_specular(unsigned n, unsigned evals, ltc_arena *a)
{
    static const double rs[8] = {0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0};
    ltc_mapper mp;
    unsigned ri, k;
    if (ltc_mapper_init_mlp(&mp, NULL, NULL) != LTC_OK)
        return;
    printf("\nPrincipled's specular lobe (separable Smith) against the mapper's GGX lobe (fitted to height-correlated "
           "Smith), %% (the lobe metric, mean of 32 angles over 0..89 deg):\n");
    printf("roughness | mapper lobe | best LTC per state\n");
    for (ri = 0; ri < 8; ri++) {
        double em = 0.0, eb = 0.0;
        for (k = 0; k < 32; k++) {
            double theta = 89.0 * k / 31.0 * DEG_TO_RAD;
            ltc__principled_state s;
            ltc__target_metric m;
            ltc_lobe_params lp;
            ltc__lobe_d p;
            ltc_arena_mark mk = ltc_arena_save(a);
            ltc__principled_state_init(&s, theta, rs[ri]);
            if (ltc__target_metric_init(&m, a, ltc__principled_specular_target(&s), n, 17u + k) != LTC_OK ||
                ltc_mapper_eval(&mp, (float)theta, (float)rs[ri], &lp, NULL, NULL) != LTC_OK)
                return;
            p.theta_t = lp.theta_t, p.m11 = lp.m11, p.m22 = lp.m22, p.m31 = lp.m31, p.amp = 1.0;
            em += ltc__target_metric_eval(&m, &p, 1, NULL) / 32.0;
            eb += ltc__target_fit(&m, &p, evals) / 32.0;
            ltc_arena_rewind(a, mk);
        }
        printf("%-9.2f | %11.3f | %18.3f\n", rs[ri], 100.0 * em, 100.0 * eb);
    }
}

int cmd_fit_principled(int argc, char **argv)
{
    unsigned long threads = 0, n = 4096, evals = 400;
    const char *out_c = NULL;
    int i, quiet = 0, force = 0, report = 0, rc = 0;
    unsigned w, k, row;
    tool_port tp;
    tool_arena ta;
    tool_outputs outs;
    principled_job j;
    tool_progress pr;
    double t0;
    tool_opt opts[] = {
        TOOL_OPTION("--samples", "N", TOOL_OPT_UINT, 1 ? &n : (unsigned long *)0, 2.0, 1048576.0, 0u, TOOL_OPT_EVEN,
                    0, "samples per cell's metric (half from the target, half from the LTC)"),
        TOOL_UINT("--evals", "N", &evals, 20, 100000, "Nelder-Mead evaluations per cell"),
        TOOL_STRING("--out-c", "FILE", &out_c, "write the table as C source (core/data/ltc_principled_data.c)"),
        TOOL_FLAG("--report", &report, "also: the mapper's GGX lobe against Principled's specular lobe"),
        TOOL_FLAG("--force", &force, "--out-c may replace a file ltcir did not write"),
        TOOL_THREADS(&threads),
        TOOL_FLAG("--quiet", &quiet, "no progress bar"),
    };
    tool_cmd cmd = TOOL_CMD(PROG,
                            "Regenerates the table of Blender's Principled BSDF v1 lobes: per cell of the mapper LUT's "
                            "64 x 64 states an LTC fitted to its Burley diffuse lobe (Nelder-Mead on the lobe metric), "
                            "the diffuse albedo and the specular Fresnel terms; prints the fit's error per roughness; "
                            "--out-c writes it as the C source core/data/ltc_principled_data.c is.",
                            opts);
    i = tool_args_parse(&cmd, argc, argv);
    if (i != TOOL_ARGS_RUN)
        return i;
    tool_outputs_init(&outs, cmd.prog, force);
    if (out_c && tool_outputs_claim(&outs, out_c, "--out-c")) { /* before the work */
        tool_outputs_free(&outs);
        return 1;
    }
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
    memset(&ta, 0, sizeof ta);
    if (!j.table || !j.err || tool_arena_init(&ta, (size_t)w * (ltc__target_metric_bytes(j.n) + 128) + 4096)) {
        rc = 1;
        goto done;
    }
    ltc_arena_alloc_array(&ta.arena, w, sizeof(ltc_arena), 0, (void **)&j.scratch);
    for (k = 0; k < w; k++)
        ltc_arena_split(&ta.arena, ltc__target_metric_bytes(j.n) + 64, &j.scratch[k]);
    t0 = tool_seconds();
    tool_progress_begin(&pr, "fit-principled", LTC_LUT_SIZE, quiet);
    for (row = 0; row < LTC_LUT_SIZE; row += 8) { /* rounds of 8 rows; each row is one task */
        j.row0 = row;
        ltc_port_run(&tp.port, 8, row_task, &j);
        tool_progress_update(&pr, row + 8);
    }
    tool_progress_end(&pr);
    if (j.st != LTC_OK) {
        fprintf(stderr, PROG ": scratch arena too small (internal error)\n");
        rc = 1;
        goto done;
    }
    {
        double mean = 0.0, worst = 0.0;
        unsigned ir;
        for (k = 0; k < LTC_LUT_SIZE * LTC_LUT_SIZE; k++) {
            mean += j.err[k] / (LTC_LUT_SIZE * LTC_LUT_SIZE);
            worst = j.err[k] > worst ? j.err[k] : worst;
        }
        printf("fit-principled: %d x %d cells, %lu samples, %lu evaluations, %u workers, %.1f s; the diffuse lobe's fit: "
               "mean error %.3f %%, worst %.3f %%\n",
               LTC_LUT_SIZE, LTC_LUT_SIZE, n, evals, w, tool_seconds() - t0, 100.0 * mean, 100.0 * worst);
        printf("roughness | diffuse fit error %% (mean, worst over the row's 64 angles) | diffuse albedo at 0 / 60 / 89.5 "
               "deg | specular fresnel_a, fresnel_b at 0 deg\n");
        for (ir = 0; ir < LTC_LUT_SIZE; ir += 9) {
            double m = 0.0, wr = 0.0;
            const float *c0 = j.table + (size_t)ir * LTC_LUT_SIZE * LTC_LUT_CHANNELS;
            unsigned k60 = (unsigned)(sqrt(1.0 - cos(60.0 * DEG_TO_RAD)) * N1 + 0.5);
            for (k = 0; k < LTC_LUT_SIZE; k++) {
                double e = j.err[ir * LTC_LUT_SIZE + k];
                m += e / LTC_LUT_SIZE;
                wr = e > wr ? e : wr;
            }
            printf("%-9.3f | %.3f %.3f | %.4f %.4f %.4f | %.4f %.4f\n", (double)ir / N1, 100.0 * m, 100.0 * wr,
                   (double)c0[4], (double)c0[k60 * LTC_LUT_CHANNELS + 4], (double)c0[N1 * LTC_LUT_CHANNELS + 4],
                   (double)c0[5], (double)c0[6]);
        }
    }
    if (report)
        report_specular(j.n, j.evals, &j.scratch[0]);
    if (out_c) {
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        if (!f) {
            rc = 1;
            goto done;
        }
        fprintf(f, "/* core/data/ltc_principled_data.c -- GENERATED, do not edit. Regenerate with\n"
                   " *     ltcir fit-principled --samples %lu --evals %lu --out-c core/data/ltc_principled_data.c\n"
                   " * Blender's Principled BSDF v1 lobes on the mapper LUT's grid (ltcir/lut.h): [roughness i/63][u j/63,\n"
                   " * cos theta = 1 - u^2 (theta <= 89.5 deg)][7]: the Burley diffuse lobe's LTC as the packed M^-1\n"
                   " * {a, b, c, d} (ltcir/ltc.h), its albedo, and the specular lobe's fresnel_a, fresnel_b (separable\n"
                   " * Smith, the normalised dielectric Fresnel of index 1.5). */\n",
                n, evals);
        fprintf(f, "#include \"../mapper_internal.h\"\n\nconst float ltc__principled_data[LTC_LUT_SIZE * LTC_LUT_SIZE * "
                   "LTC_LUT_CHANNELS] = {\n");
        for (k = 0; k < LTC_LUT_SIZE * LTC_LUT_SIZE; k++) {
            unsigned c;
            fprintf(f, "   ");
            for (c = 0; c < LTC_LUT_CHANNELS; c++)
                fprintf(f, " %.8ef,", (double)j.table[k * LTC_LUT_CHANNELS + c]);
            fprintf(f, "\n");
        }
        fprintf(f, "};\n");
        if (fclose(f) != 0) {
            free(buf);
            rc = 1;
            goto done;
        }
        rc = tool_outputs_write_bytes(&outs, out_c, "--out-c", buf, len);
        free(buf);
        if (!rc)
            printf("wrote %s\n", out_c);
    }
done:
    if (ta.block)
        tool_arena_free(&ta);
    free(j.table);
    free(j.err);
    tool_port_stop(&tp);
    tool_outputs_free(&outs);
    return rc;
}
