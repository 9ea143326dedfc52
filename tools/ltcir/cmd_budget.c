/* ltcir budget -- the memory-budget table: arena bytes of each typical job, verified exact. */
#include <stdio.h>

#include "../common/budget.h"
#include "commands.h"
#include "tool_args.h"

int cmd_budget(int argc, char **argv)
{
    size_t i;
    int markdown = 0, failures = 0, rc;
    tool_opt opts[] = {
        TOOL_FLAG("--markdown", &markdown, "print a Markdown table (the README's) instead of `job bytes exact` lines"),
    };
    tool_cmd c = TOOL_CMD("ltcir budget",
                          "The arena bytes of each typical job, each verified to run in exactly that size and to fail "
                          "cleanly with one byte less. Exit status 1 if a prediction is off.",
                          opts);
    rc = tool_args_parse(&c, argc, argv);
    if (rc != TOOL_ARGS_RUN)
        return rc;
    if (markdown) {
        printf("| job | what | arena bytes | KiB | exact size runs | one byte less |\n");
        printf("| --- | --- | ---: | ---: | --- | --- |\n");
    }
    for (i = 0; i < budget_job_count(); i++) {
        const budget_job *job = budget_job_at(i);
        budget_result r;
        char msg[256];
        int ok = budget_verify(job, &r, msg, sizeof msg);
        failures += !ok;
        if (markdown)
            printf("| `%s` | %s | %zu | %.1f | %s | %s |\n", job->name, job->description, r.predicted,
                   (double)r.predicted / 1024.0, r.exact == LTC_OK ? "yes" : ltc_status_str(r.exact),
                   r.one_less == LTC_ERR_NOMEM ? "fails cleanly (arena too small)" : ltc_status_str(r.one_less));
        else
            printf("%s %zu %s\n", job->name, r.predicted, ok ? "exact" : msg);
        if (!ok)
            fprintf(stderr, "ltcir budget: %s\n", msg);
    }
    return failures ? 1 : 0;
}
