/* tests/ports/test_ports.c -- the serial and pthread ports: ordering, every task once, zero tasks, more
 * tasks than workers, bitwise determinism of a partitioned reduction for 1, 2 and 8 workers. */
#include <stdint.h>

#include "ltcir/ltcir.h"
#include "ltcir/port_serial.h"
#ifdef LTC_TEST_HAVE_PTHREAD
#  include "ltcir/port_pthread.h"
#  include <pthread.h>
#endif
#include "ltc_test.h"

#define MAX_TASKS 4096

typedef struct record {
    size_t order[MAX_TASKS];
    unsigned hits[MAX_TASKS];
    unsigned worker[MAX_TASKS];
    size_t n;
} record;

static void record_task(void *arg, size_t task, unsigned worker)
{
    record *r = (record *)arg;
#ifdef LTC_TEST_HAVE_PTHREAD
    static pthread_mutex_t mu = PTHREAD_MUTEX_INITIALIZER;
    pthread_mutex_lock(&mu);
#endif
    r->order[r->n++] = task;
    r->hits[task]++;
    r->worker[task] = worker;
#ifdef LTC_TEST_HAVE_PTHREAD
    pthread_mutex_unlock(&mu);
#endif
}

static void t_serial_order(void)
{
    static record r;
    ltc_port port;
    size_t i;
    ltc_port_serial(&port);
    CHECK(ltc_port_validate(&port, NULL) == LTC_OK);
    CHECK(ltc_port_workers(&port) == 1u);
    memset(&r, 0, sizeof r);
    CHECK(ltc_port_run(&port, 100, record_task, &r) == LTC_OK);
    CHECK_EQ_INT(r.n, 100);
    for (i = 0; i < 100; i++) {
        CHECK_EQ_INT(r.order[i], i); /* in order */
        CHECK(r.worker[i] == 0u);
    }
    /* NULL port: the same, inline */
    memset(&r, 0, sizeof r);
    CHECK(ltc_port_run(NULL, 10, record_task, &r) == LTC_OK);
    CHECK_EQ_INT(r.n, 10);
    CHECK_EQ_INT(r.order[9], 9);
    /* zero tasks never calls fn */
    memset(&r, 0, sizeof r);
    CHECK(ltc_port_run(&port, 0, record_task, &r) == LTC_OK);
    CHECK_EQ_INT(r.n, 0);
    CHECK(ltc_port_run(&port, 3, NULL, &r) == LTC_ERR_INVALID_ARG);
}

static void t_validate(void)
{
    ltc_port port;
    ltc_error err;
    ltc_error_clear(&err);
    CHECK(ltc_port_validate(NULL, &err) == LTC_ERR_INVALID_ARG);
    ltc_port_serial(&port);
    port.version = LTC_PORT_VERSION + 1;
    CHECK(ltc_port_validate(&port, &err) == LTC_ERR_VERSION);
    CHECK(strstr(err.message, "version") != NULL);
    CHECK(ltc_port_run(&port, 1, record_task, NULL) == LTC_ERR_INVALID_ARG);
    ltc_port_serial(&port);
    port.parallel_for = NULL;
    CHECK(ltc_port_validate(&port, &err) == LTC_ERR_INVALID_ARG);
    CHECK(strstr(err.message, "parallel_for") != NULL);
}

static void t_partition(void)
{
    size_t b, e, t, n, g, covered;
    CHECK_EQ_INT(ltc_partition_count(0, 16), 0);
    CHECK_EQ_INT(ltc_partition_count(16, 16), 1);
    CHECK_EQ_INT(ltc_partition_count(17, 16), 2);
    CHECK_EQ_INT(ltc_partition_count(5, 0), 5); /* grain 0 means 1 */
    for (n = 0; n < 70; n++) {
        for (g = 1; g < 9; g++) {
            covered = 0;
            for (t = 0; t < ltc_partition_count(n, g); t++) {
                ltc_partition_range(n, g, t, &b, &e);
                CHECK(b == covered && e > b && e <= n);
                covered = e;
            }
            CHECK_EQ_INT(covered, n);
        }
    }
    ltc_partition_range(10, 4, 99, &b, &e); /* past the end: empty */
    CHECK(b == 10 && e == 10);
    ltc_partition_range(SIZE_MAX, SIZE_MAX / 2, 2, &b, &e);
    CHECK(b == SIZE_MAX - 1 && e == SIZE_MAX);
}

/* The reduction every core loop does: fixed chunks, one partial per task, partials combined in task order.
 * The summands span many magnitudes, so any change of association would change the float result. */
#define RN 100000
#define GRAIN 777
typedef struct reduce_job {
    const float *x;
    float partial[RN / GRAIN + 1];
} reduce_job;

static void reduce_task(void *arg, size_t task, unsigned worker)
{
    reduce_job *j = (reduce_job *)arg;
    size_t b, e, i;
    float s = 0.0f;
    (void)worker;
    ltc_partition_range(RN, GRAIN, task, &b, &e);
    for (i = b; i < e; i++)
        s += j->x[i] * j->x[i] - 0.5f * j->x[i];
    j->partial[task] = s;
}

static uint32_t reduce_with(const ltc_port *port, const float *x)
{
    static reduce_job job;
    size_t t, n = ltc_partition_count(RN, GRAIN);
    float s = 0.0f;
    uint32_t bits;
    job.x = x;
    memset(job.partial, 0xFF, sizeof job.partial);
    CHECK(ltc_port_run(port, n, reduce_task, &job) == LTC_OK);
    for (t = 0; t < n; t++)
        s += job.partial[t];
    memcpy(&bits, &s, sizeof bits);
    return bits;
}

static float xs[RN];

static void make_xs(void)
{
    ltc_test_rng r = {7};
    size_t i;
    for (i = 0; i < RN; i++)
        xs[i] = (float)(pow(10.0, 6.0 * ltc_test_uniform(&r) - 3.0) * (ltc_test_uniform(&r) - 0.3));
}

#ifdef LTC_TEST_HAVE_PTHREAD
static unsigned char pool_mem[1 << 16];

static ltc_pthread_pool *start_pool(unsigned n, ltc_port *port)
{
    ltc_pthread_pool *pool = NULL;
    ltc_error err;
    size_t need = ltc_pthread_pool_bytes(n);
    CHECK(need > 0 && need <= sizeof pool_mem);
    ltc_error_clear(&err);
    CHECK_MSG(ltc_pthread_pool_start(&pool, n, pool_mem, need, &err) == LTC_OK, "%s", err.message);
    if (pool) {
        ltc_pthread_pool_port(pool, port);
        CHECK(ltc_port_validate(port, NULL) == LTC_OK);
        CHECK(ltc_port_workers(port) == n);
    }
    return pool;
}

static void t_pthread_tasks(void)
{
    static record r;
    static const unsigned counts[] = {1, 2, 3, 8};
    static const size_t tasks[] = {0, 1, 2, 7, 8, 9, 1000, MAX_TASKS};
    size_t c, k, i;
    for (c = 0; c < sizeof counts / sizeof counts[0]; c++) {
        ltc_port port;
        ltc_pthread_pool *pool = start_pool(counts[c], &port);
        if (!pool)
            continue;
        for (k = 0; k < sizeof tasks / sizeof tasks[0]; k++) {
            memset(&r, 0, sizeof r);
            CHECK(ltc_port_run(&port, tasks[k], record_task, &r) == LTC_OK);
            CHECK_EQ_INT(r.n, tasks[k]); /* more tasks than workers, fewer, none */
            for (i = 0; i < tasks[k]; i++) {
                CHECK_MSG(r.hits[i] == 1u, "%u workers, %zu tasks: task %zu ran %u times", counts[c], tasks[k], i,
                          r.hits[i]);
                CHECK(r.worker[i] < counts[c]);
            }
        }
        CHECK(ltc_pthread_pool_stop(pool) == LTC_OK);
    }
}

typedef struct nest_arg {
    const ltc_port *port;
    ltc_status inner;
} nest_arg;

static void nop_task(void *arg, size_t task, unsigned worker)
{
    (void)arg, (void)task, (void)worker;
}

static void nest_task(void *arg, size_t task, unsigned worker)
{
    nest_arg *n = (nest_arg *)arg;
    if (task == 0 && worker == 0)
        n->inner = ltc_port_run(n->port, 4, nop_task, NULL);
}

static void t_pthread_errors(void)
{
    ltc_pthread_pool *pool = NULL;
    ltc_port port;
    ltc_error err;
    nest_arg n;
    size_t need = ltc_pthread_pool_bytes(4);
    ltc_error_clear(&err);
    CHECK(ltc_pthread_pool_bytes(0) == 0 && ltc_pthread_pool_bytes(LTC_PTHREAD_MAX_WORKERS + 1) == 0);
    CHECK(ltc_pthread_pool_start(&pool, 4, pool_mem, need - LTC_ARENA_BASE_ALIGN, &err) == LTC_ERR_NOMEM);
    CHECK(pool == NULL && strstr(err.message, "needed") != NULL);
    CHECK(ltc_pthread_pool_start(&pool, 0, pool_mem, sizeof pool_mem, &err) == LTC_ERR_INVALID_ARG);
    CHECK(ltc_pthread_pool_start(&pool, 2, NULL, 100, &err) == LTC_ERR_INVALID_ARG);
    /* memory at an odd address works: the size includes alignment slack */
    CHECK(ltc_pthread_pool_start(&pool, 4, pool_mem + 1, need, &err) == LTC_OK);
    ltc_pthread_pool_port(pool, &port);
    /* a nested call from inside a task is refused, not deadlocked */
    n.port = &port;
    n.inner = LTC_OK;
    CHECK(ltc_port_run(&port, 8, nest_task, &n) == LTC_OK);
    CHECK(n.inner == LTC_ERR_STATE);
    CHECK(ltc_pthread_pool_stop(pool) == LTC_OK);
    CHECK(ltc_pthread_cpu_count() >= 1u);
}
#endif

/* A port written the way a stranger might: 3 "workers" on one thread, tasks in reverse order. */
static unsigned reverse_workers(void *user)
{
    (void)user;
    return 3u;
}

static ltc_status reverse_parallel_for(void *user, size_t n_tasks, ltc_task_fn fn, void *arg)
{
    size_t i;
    (void)user;
    for (i = n_tasks; i-- > 0;)
        fn(arg, i, (unsigned)(i % 3u));
    return LTC_OK;
}

static void t_determinism(void)
{
    ltc_port serial, reverse;
    uint32_t ref;
    make_xs();
    ltc_port_serial(&serial);
    ref = reduce_with(&serial, xs);
    CHECK(reduce_with(NULL, xs) == ref);
    reverse.version = LTC_PORT_VERSION;
    reverse.user = NULL;
    reverse.worker_count = reverse_workers;
    reverse.parallel_for = reverse_parallel_for;
    CHECK(ltc_port_validate(&reverse, NULL) == LTC_OK);
    CHECK(reduce_with(&reverse, xs) == ref);
#ifdef LTC_TEST_HAVE_PTHREAD
    {
        static const unsigned counts[] = {1, 2, 8};
        size_t c;
        int rep;
        for (c = 0; c < sizeof counts / sizeof counts[0]; c++) {
            ltc_port port;
            ltc_pthread_pool *pool = start_pool(counts[c], &port);
            if (!pool)
                continue;
            for (rep = 0; rep < 20; rep++)
                CHECK_MSG(reduce_with(&port, xs) == ref, "%u workers, repetition %d", counts[c], rep);
            CHECK(ltc_pthread_pool_stop(pool) == LTC_OK);
        }
    }
#endif
    /* the check has teeth: summing in another order gives other bits */
    {
        float s = 0.0f;
        uint32_t bits;
        size_t i;
        for (i = RN; i-- > 0;)
            s += xs[i] * xs[i] - 0.5f * xs[i];
        memcpy(&bits, &s, sizeof bits);
        CHECK(bits != ref);
    }
}

#ifdef LTC_TEST_HAVE_PTHREAD
#  define PTHREAD_CASES                                                                   \
      , {"pthread_tasks", t_pthread_tasks}, {"pthread_errors", t_pthread_errors}
#else
#  define PTHREAD_CASES
#endif

LTC_TEST_MAIN({"serial_order", t_serial_order}, {"validate", t_validate},
              {"partition", t_partition},
              {"determinism", t_determinism} PTHREAD_CASES)
