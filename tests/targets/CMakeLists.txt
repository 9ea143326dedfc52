# Memory budgets of the typical jobs (tools/common/budget_jobs.c): exact sizes, one byte less fails.
if(TARGET ltcir_tool_common)
  ltc_add_test_cases(test_budget AREA budget SOURCES test_budget.c CASES all_jobs detects_errors
    LIBS ltcir_tool_common)
endif()
