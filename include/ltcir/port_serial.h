/* ltcir/port_serial.h -- the single-core port (library ltcir_port_serial): tasks run in order on the
 * calling thread. The first-class configuration for bare-metal targets; needs no OS. */
#ifndef LTCIR_PORT_SERIAL_H
#define LTCIR_PORT_SERIAL_H

#include "port.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Fill `port` with the serial port (worker_count 1). Needs no memory and no cleanup. */
void ltc_port_serial(ltc_port *port);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_PORT_SERIAL_H */
