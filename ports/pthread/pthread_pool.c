/* ports/pthread/pthread_pool.c -- a POSIX thread pool in caller memory, implementing ltc_port. */
#include <pthread.h>
#include <string.h>
#include <unistd.h>

#include "ltcir/arena.h"
#include "ltcir/port_pthread.h"

typedef struct pool_worker {
    struct ltc_pthread_pool *pool;
    unsigned index;
} pool_worker;

struct ltc_pthread_pool {
    pthread_mutex_t mu;
    pthread_cond_t work_cv; /* a new job or stop */
    pthread_cond_t done_cv; /* the current job finished */
    unsigned n_workers;     /* including the calling thread */
    unsigned n_started;     /* threads created */
    pthread_t *threads;     /* n_workers - 1 */
    pool_worker *workers;   /* n_workers - 1 */
    /* the current job, guarded by mu */
    ltc_task_fn fn;
    void *arg;
    size_t n_tasks;
    size_t next;
    size_t completed;
    unsigned in_job;        /* threads inside the job loop */
    unsigned long generation;
    int busy;
    int stop;
};

/* Take tasks until none is left. Called with mu held; returns with mu held. */
static void run_tasks(ltc_pthread_pool *p, unsigned worker)
{
    while (p->next < p->n_tasks) {
        size_t task = p->next++;
        ltc_task_fn fn = p->fn;
        void *arg = p->arg;
        pthread_mutex_unlock(&p->mu);
        fn(arg, task, worker);
        pthread_mutex_lock(&p->mu);
        p->completed++;
    }
}

static void *worker_main(void *opaque)
{
    pool_worker *w = (pool_worker *)opaque;
    ltc_pthread_pool *p = w->pool;
    unsigned long seen = 0;
    pthread_mutex_lock(&p->mu);
    seen = p->generation;
    for (;;) {
        while (!p->stop && p->generation == seen)
            pthread_cond_wait(&p->work_cv, &p->mu);
        if (p->stop)
            break;
        seen = p->generation;
        p->in_job++;
        run_tasks(p, w->index);
        p->in_job--;
        if (p->in_job == 0 && p->completed == p->n_tasks)
            pthread_cond_signal(&p->done_cv);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

static unsigned pool_worker_count(void *user)
{
    return ((ltc_pthread_pool *)user)->n_workers;
}

static ltc_status pool_parallel_for(void *user, size_t n_tasks, ltc_task_fn fn, void *arg)
{
    ltc_pthread_pool *p = (ltc_pthread_pool *)user;
    if (!p || !fn)
        return LTC_ERR_INVALID_ARG;
    if (n_tasks == 0)
        return LTC_OK;
    pthread_mutex_lock(&p->mu);
    if (p->busy || p->stop) {
        pthread_mutex_unlock(&p->mu);
        return LTC_ERR_STATE;
    }
    p->busy = 1;
    p->fn = fn;
    p->arg = arg;
    p->n_tasks = n_tasks;
    p->next = 0;
    p->completed = 0;
    if (p->n_started > 0 && n_tasks > 1) {
        p->generation++;
        pthread_cond_broadcast(&p->work_cv);
    }
    run_tasks(p, 0u);
    while (p->completed < p->n_tasks || p->in_job > 0)
        pthread_cond_wait(&p->done_cv, &p->mu);
    p->fn = NULL;
    p->arg = NULL;
    p->n_tasks = 0;
    p->next = 0;
    p->completed = 0;
    p->busy = 0;
    pthread_mutex_unlock(&p->mu);
    return LTC_OK;
}

/* The allocations ltc_pthread_pool_start makes, in order, from an arena on the caller's buffer. */
static size_t pool_layout(unsigned n_workers)
{
    size_t off = 0, extra = n_workers - 1u;
    off += ltc_arena_cost(off, sizeof(ltc_pthread_pool), 0);
    off += ltc_arena_cost(off, extra * sizeof(pthread_t), 0);
    off += ltc_arena_cost(off, extra * sizeof(pool_worker), 0);
    return off;
}

size_t ltc_pthread_pool_bytes(unsigned n_workers)
{
    if (n_workers < 1u || n_workers > LTC_PTHREAD_MAX_WORKERS)
        return 0;
    return pool_layout(n_workers) + (LTC_ARENA_BASE_ALIGN - 1u);
}

static void join_started(ltc_pthread_pool *p)
{
    unsigned i;
    pthread_mutex_lock(&p->mu);
    p->stop = 1;
    pthread_cond_broadcast(&p->work_cv);
    pthread_mutex_unlock(&p->mu);
    for (i = 0; i < p->n_started; i++)
        pthread_join(p->threads[i], NULL);
    p->n_started = 0;
}

ltc_status ltc_pthread_pool_start(ltc_pthread_pool **pool, unsigned n_workers, void *mem, size_t mem_size,
                                  ltc_error *err)
{
    ltc_arena a;
    ltc_pthread_pool *p;
    void *threads, *workers, *block;
    unsigned i, extra;
    if (pool)
        *pool = NULL;
    if (!pool || !mem)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "pthread pool: %s is NULL", pool ? "mem" : "pool");
    if (n_workers < 1u || n_workers > LTC_PTHREAD_MAX_WORKERS)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "pthread pool: n_workers %u outside 1..%u", n_workers,
                             LTC_PTHREAD_MAX_WORKERS);
    extra = n_workers - 1u;
    ltc_arena_init(&a, mem, mem_size);
    if (ltc_arena_alloc(&a, sizeof *p, 0, &block) != LTC_OK ||
        ltc_arena_alloc_array(&a, extra, sizeof(pthread_t), 0, &threads) != LTC_OK ||
        ltc_arena_alloc_array(&a, extra, sizeof(pool_worker), 0, &workers) != LTC_OK)
        return ltc_error_set(err, LTC_ERR_NOMEM, "pthread pool: %zu bytes given, %zu needed", mem_size,
                             ltc_pthread_pool_bytes(n_workers));
    p = (ltc_pthread_pool *)block;
    memset(p, 0, sizeof *p);
    p->n_workers = n_workers;
    p->threads = (pthread_t *)threads;
    p->workers = (pool_worker *)workers;
    if (pthread_mutex_init(&p->mu, NULL) != 0)
        return ltc_error_set(err, LTC_ERR_PORT, "pthread pool: pthread_mutex_init failed");
    if (pthread_cond_init(&p->work_cv, NULL) != 0) {
        pthread_mutex_destroy(&p->mu);
        return ltc_error_set(err, LTC_ERR_PORT, "pthread pool: pthread_cond_init failed");
    }
    if (pthread_cond_init(&p->done_cv, NULL) != 0) {
        pthread_cond_destroy(&p->work_cv);
        pthread_mutex_destroy(&p->mu);
        return ltc_error_set(err, LTC_ERR_PORT, "pthread pool: pthread_cond_init failed");
    }
    for (i = 0; i < extra; i++) {
        p->workers[i].pool = p;
        p->workers[i].index = i + 1u;
        if (pthread_create(&p->threads[i], NULL, worker_main, &p->workers[i]) != 0) {
            join_started(p);
            pthread_cond_destroy(&p->done_cv);
            pthread_cond_destroy(&p->work_cv);
            pthread_mutex_destroy(&p->mu);
            return ltc_error_set(err, LTC_ERR_PORT, "pthread pool: could not create worker %u of %u", i + 1u,
                                 n_workers);
        }
        p->n_started++;
    }
    *pool = p;
    return LTC_OK;
}

void ltc_pthread_pool_port(ltc_pthread_pool *pool, ltc_port *port)
{
    if (!port)
        return;
    port->version = LTC_PORT_VERSION;
    port->user = pool;
    port->worker_count = pool_worker_count;
    port->parallel_for = pool_parallel_for;
}

ltc_status ltc_pthread_pool_stop(ltc_pthread_pool *pool)
{
    int busy;
    if (!pool)
        return LTC_ERR_INVALID_ARG;
    pthread_mutex_lock(&pool->mu);
    busy = pool->busy;
    pthread_mutex_unlock(&pool->mu);
    if (busy)
        return LTC_ERR_STATE;
    join_started(pool);
    pthread_cond_destroy(&pool->done_cv);
    pthread_cond_destroy(&pool->work_cv);
    pthread_mutex_destroy(&pool->mu);
    return LTC_OK;
}

unsigned ltc_pthread_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    if (n < 1)
        return 1u;
    if (n > (long)LTC_PTHREAD_MAX_WORKERS)
        return LTC_PTHREAD_MAX_WORKERS;
    return (unsigned)n;
}
