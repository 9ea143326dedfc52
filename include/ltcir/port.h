/* ltcir/port.h -- the threading port: a versioned vtable through which core runs every long loop.
 *
 * Core never creates threads. A computation that can run in parallel cuts its work into a number of tasks
 * that depends only on the problem (never on the worker count), hands them to the port, and combines the
 * tasks' results in task order. So results are bitwise identical whether the port runs tasks in order on
 * one core (ports/serial), or spreads them over 2 or 64 threads (ports/pthread).
 *
 * Writing a port (an RTOS, OpenMP, a job system): fill an ltc_port with version = LTC_PORT_VERSION and your
 * functions. parallel_for must call fn(arg, task, worker) exactly once for every task in [0, n_tasks), with
 * worker in [0, worker_count) and no two tasks running on the same worker at once, and return only after
 * every call has returned. Tasks may run in any order and concurrently. Later versions append fields; core
 * reads a field only when `version` says it is there.
 */
#ifndef LTCIR_PORT_H
#define LTCIR_PORT_H

#include <stddef.h>
#include <stdint.h>
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LTC_PORT_VERSION 1u

/* One task: `task` in [0, n_tasks), `worker` in [0, worker_count) (for per-worker scratch memory). */
typedef void (*ltc_task_fn)(void *arg, size_t task, unsigned worker);

typedef struct ltc_port {
    uint32_t version;                          /* LTC_PORT_VERSION this port was written against */
    void *user;                                /* passed back to every function below */
    unsigned (*worker_count)(void *user);      /* >= 1; constant for the port's lifetime */
    ltc_status (*parallel_for)(void *user, size_t n_tasks, ltc_task_fn fn, void *arg);
} ltc_port;

/* Check that a port is usable by this build: non-NULL functions, a known version, worker_count >= 1. */
ltc_status ltc_port_validate(const ltc_port *port, ltc_error *err);

/* Run tasks [0, n_tasks) through `port`, or in order on the calling thread when port is NULL.
 * n_tasks == 0 returns LTC_OK without calling fn. */
ltc_status ltc_port_run(const ltc_port *port, size_t n_tasks, ltc_task_fn fn, void *arg);

/* Worker count of `port` (1 for NULL). */
unsigned ltc_port_workers(const ltc_port *port);

/* The fixed work partition every core loop uses: `n_items` items cut into chunks of `grain` items (the last
 * may be shorter). Depends on nothing but its arguments. */
size_t ltc_partition_count(size_t n_items, size_t grain);
void ltc_partition_range(size_t n_items, size_t grain, size_t task, size_t *begin, size_t *end);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_PORT_H */
