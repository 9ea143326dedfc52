/* ltcir/port_pthread.h -- a POSIX-threads pool (library ltcir_port_pthread) whose memory the caller owns.
 *
 *     size_t n = ltc_pthread_pool_bytes(4);
 *     void *mem = malloc(n);                 (any buffer of n bytes, aligned to LTC_ARENA_BASE_ALIGN or not)
 *     ltc_pthread_pool *pool;
 *     ltc_port port;
 *     if (ltc_pthread_pool_start(&pool, 4, mem, n, &err) != LTC_OK) ...
 *     ltc_pthread_pool_port(pool, &port);     (hand &port to core)
 *     ...
 *     ltc_pthread_pool_stop(pool);            (joins the workers; then free(mem))
 *
 * `n_workers` counts the calling thread: the pool starts n_workers - 1 threads and the thread that calls
 * parallel_for works too, as worker 0. One parallel_for runs at a time per pool; a second concurrent or
 * nested call returns LTC_ERR_STATE.
 */
#ifndef LTCIR_PORT_PTHREAD_H
#define LTCIR_PORT_PTHREAD_H

#include "port.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LTC_PTHREAD_MAX_WORKERS 256u

typedef struct ltc_pthread_pool ltc_pthread_pool;

/* Bytes a pool of n_workers (1..LTC_PTHREAD_MAX_WORKERS) needs, alignment slack included; 0 if out of range. */
size_t ltc_pthread_pool_bytes(unsigned n_workers);

/* Start a pool in `mem`. LTC_ERR_NOMEM if mem_size < ltc_pthread_pool_bytes(n_workers); LTC_ERR_PORT if a
 * thread could not be created (the threads already started are joined first). */
ltc_status ltc_pthread_pool_start(ltc_pthread_pool **pool, unsigned n_workers, void *mem, size_t mem_size,
                                  ltc_error *err);

/* Fill `port` with this pool's vtable. */
void ltc_pthread_pool_port(ltc_pthread_pool *pool, ltc_port *port);

/* Join all workers. The memory may be released afterwards. LTC_ERR_STATE while a parallel_for runs. */
ltc_status ltc_pthread_pool_stop(ltc_pthread_pool *pool);

/* The number of online CPUs (>= 1), a sensible default for n_workers. */
unsigned ltc_pthread_cpu_count(void);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_PORT_PTHREAD_H */
