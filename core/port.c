/* core/port.c -- validating and driving a threading port; the fixed work partition. */
#include "ltcir/port.h"

ltc_status ltc_port_validate(const ltc_port *port, ltc_error *err)
{
    if (!port)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "port is NULL");
    if (port->version < 1u || port->version > LTC_PORT_VERSION)
        return ltc_error_set(err, LTC_ERR_VERSION, "port version %u unknown (this build knows 1..%u)",
                             (unsigned)port->version, LTC_PORT_VERSION);
    if (!port->worker_count || !port->parallel_for)
        return ltc_error_set(err, LTC_ERR_INVALID_ARG, "port has a NULL %s function",
                             port->worker_count ? "parallel_for" : "worker_count");
    if (port->worker_count(port->user) < 1u)
        return ltc_error_set(err, LTC_ERR_PORT, "port reports 0 workers");
    return LTC_OK;
}

ltc_status ltc_port_run(const ltc_port *port, size_t n_tasks, ltc_task_fn fn, void *arg)
{
    size_t i;
    if (!fn)
        return LTC_ERR_INVALID_ARG;
    if (n_tasks == 0)
        return LTC_OK;
    if (!port) {
        for (i = 0; i < n_tasks; i++)
            fn(arg, i, 0);
        return LTC_OK;
    }
    if (!port->parallel_for || port->version < 1u || port->version > LTC_PORT_VERSION)
        return LTC_ERR_INVALID_ARG;
    return port->parallel_for(port->user, n_tasks, fn, arg);
}

unsigned ltc_port_workers(const ltc_port *port)
{
    unsigned n;
    if (!port || !port->worker_count)
        return 1u;
    n = port->worker_count(port->user);
    return n ? n : 1u;
}

size_t ltc_partition_count(size_t n_items, size_t grain)
{
    if (grain == 0)
        grain = 1;
    return n_items / grain + (n_items % grain != 0);
}

void ltc_partition_range(size_t n_items, size_t grain, size_t task, size_t *begin, size_t *end)
{
    size_t b, e;
    if (grain == 0)
        grain = 1;
    b = task > n_items / grain ? n_items : task * grain;
    e = b + grain;
    if (e > n_items || e < b)
        e = n_items;
    if (begin)
        *begin = b;
    if (end)
        *end = e;
}
