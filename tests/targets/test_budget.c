/* tests/targets/test_budget.c -- every typical job runs in exactly the arena bytes its sizing functions
 * predict, and fails cleanly with one byte less (tools/common/budget.h). */
#include "budget.h"
#include "ltc_test.h"

static void t_all_jobs(void)
{
    size_t i;
    CHECK(budget_job_count() >= 1);
    for (i = 0; i < budget_job_count(); i++) {
        char msg[256];
        budget_result r;
        int ok = budget_verify(budget_job_at(i), &r, msg, sizeof msg);
        CHECK_MSG(ok, "%s", msg);
        printf("%s\n", msg);
    }
}

/* The check itself has teeth: a job whose sizing is off by one byte, or that writes past its arena,
 * is caught. */
static size_t off_bytes(const void *cfg) { return *(const size_t *)cfg; }
static ltc_status off_run(ltc_arena *a, const void *cfg)
{
    void *p;
    (void)cfg;
    return ltc_arena_alloc(a, 1000, 1, &p);
}
static ltc_status overrun_run(ltc_arena *a, const void *cfg)
{
    unsigned char *p;
    ltc_status st = ltc_arena_alloc(a, 1000, 1, (void **)&p);
    (void)cfg;
    if (st == LTC_OK)
        p[1000 + 8] = 0; /* one past the block, inside the canary */
    return st;
}

static void t_detects_errors(void)
{
    static const size_t wrong = 999, right = 1000;
    budget_job bad = {"undersized", "", off_bytes, off_run, &wrong};
    budget_job good = {"exact", "", off_bytes, off_run, &right};
    budget_job over = {"overrun", "", off_bytes, overrun_run, &right};
    char msg[256];
    CHECK(budget_verify(&good, NULL, msg, sizeof msg) == 1);
    CHECK(budget_verify(&bad, NULL, msg, sizeof msg) == 0);
    CHECK(strstr(msg, "predicted 999") != NULL);
    CHECK(budget_verify(&over, NULL, msg, sizeof msg) == 0);
    CHECK(strstr(msg, "outside") != NULL);
}

LTC_TEST_MAIN({"all_jobs", t_all_jobs}, {"detects_errors", t_detects_errors})
