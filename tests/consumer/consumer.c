/* A tiny downstream program: arena, status, a port, the version and the build's configuration (ltcir/config.h)
 * -- through the installed headers only. */
#include <stdio.h>
#include <string.h>

#include <ltcir/ltcir.h>
#include <ltcir/port_serial.h>
#ifdef CONSUMER_PTHREAD
#  include <ltcir/port_pthread.h>
#endif

static void square(void *arg, size_t task, unsigned worker)
{
    (void)worker;
    ((double *)arg)[task] = (double)task * (double)task;
}

int main(void)
{
    static unsigned char mem[4096];
    ltc_arena arena;
    ltc_port port;
    double *v;
    double sum = 0.0;
    size_t i;
#ifdef CONSUMER_PTHREAD
    static unsigned char pool_mem[8192];
    ltc_pthread_pool *pool;
    ltc_error err;
    if (ltc_pthread_pool_start(&pool, 2, pool_mem, sizeof pool_mem, &err) != LTC_OK) {
        fprintf(stderr, "pool: %s\n", err.message);
        return 1;
    }
    ltc_pthread_pool_port(pool, &port);
#else
    ltc_port_serial(&port);
#endif
    ltc_arena_init(&arena, mem, sizeof mem);
    if (ltc_arena_alloc_array(&arena, 100, sizeof *v, 0, (void **)&v) != LTC_OK)
        return 1;
    if (ltc_port_run(&port, 100, square, v) != LTC_OK)
        return 1;
    for (i = 0; i < 100; i++)
        sum += v[i];
#ifdef CONSUMER_PTHREAD
    ltc_pthread_pool_stop(pool);
#endif
    printf("ltcir %s: sum %g, arena peak %zu bytes, %s; config.h: %s, SIMD %s, port %s\n", ltc_version(), sum,
           ltc_arena_high_water(&arena), ltc_status_str(LTC_ERR_NOMEM), LTC_CONFIG_VERSION_STRING,
           LTC_CONFIG_SIMD_BACKENDS, LTC_CONFIG_PORT);
    /* the library linked is the one the installed config.h describes */
    return (sum == 328350.0 && strcmp(ltc_version(), "0.0.0") != 0 &&
            strcmp(ltc_version(), LTC_CONFIG_VERSION_STRING) == 0 && ltc_version_number() == LTC_CONFIG_VERSION_NUMBER)
               ? 0
               : 1;
}
