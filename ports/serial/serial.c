/* ports/serial/serial.c -- tasks in order on the calling thread. */
#include "ltcir/port_serial.h"

static unsigned serial_workers(void *user)
{
    (void)user;
    return 1u;
}

static ltc_status serial_parallel_for(void *user, size_t n_tasks, ltc_task_fn fn, void *arg)
{
    size_t i;
    (void)user;
    if (!fn)
        return LTC_ERR_INVALID_ARG;
    for (i = 0; i < n_tasks; i++)
        fn(arg, i, 0u);
    return LTC_OK;
}

void ltc_port_serial(ltc_port *port)
{
    if (!port)
        return;
    port->version = LTC_PORT_VERSION;
    port->user = 0;
    port->worker_count = serial_workers;
    port->parallel_for = serial_parallel_for;
}
