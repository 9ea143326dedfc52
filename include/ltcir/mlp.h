/* ltcir/mlp.h -- the MLP of the LTC mapper (the LTC_MAPPER_MLP back end of ltcir/mapper.h, which documents
 * its inputs and output activations): the network type, the shipped default weights and the weights file.
 * A five-layer fully connected network: inputs (theta, roughness), four hidden layers, 7 raw outputs. */
#ifndef LTCIR_MLP_H
#define LTCIR_MLP_H

#include <stddef.h>
#include <stdint.h>

#include "arena.h"
#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* MLP geometry */
#define LTC_MLP_LAYERS 5
#define LTC_MLP_INPUTS 2
#define LTC_MLP_OUTPUTS 7
#define LTC_MLP_MAX_WIDTH 64
/* The weights file format version this build reads and writes (see ltc_mlp_read). */
#define LTC_MLP_FILE_VERSION 2u

/* MLP weights. Layer k maps width[k] inputs to width[k+1] outputs: out_j = b[k][j] + sum_i w[k][j*in + i]
 * in_i (row-major), width[0] = 2, width[5] = 7, hidden widths in [1, LTC_MLP_MAX_WIDTH]
 * (ltc_mlp_widths_valid). The arrays are
 * borrowed (static data or arena memory). */
typedef struct ltc_mlp {
    unsigned width[LTC_MLP_LAYERS + 1];
    const float *w[LTC_MLP_LAYERS];
    const float *b[LTC_MLP_LAYERS];
} ltc_mlp;

/* 1 when width[0] = LTC_MLP_INPUTS, width[LTC_MLP_LAYERS] = LTC_MLP_OUTPUTS and every hidden width is in
 * [1, LTC_MLP_MAX_WIDTH], else 0: the one width check of the library (ltc_mapper_init_mlp, ltc_mlp_write,
 * ltc_mlp_read and the trainer apply it). */
int ltc_mlp_widths_valid(const unsigned width[LTC_MLP_LAYERS + 1]);

/* Fill *mlp with the committed default weights (static data produced by `ltcir fit-mapper --seed N`, see
 * docs/mapper.md). */
void ltc_mlp_default(ltc_mlp *mlp);
/* Number of parameters (weights and biases) of an MLP. */
size_t ltc_mlp_param_count(const ltc_mlp *mlp);

/* Weights file, version 2 (LTC_MLP_FILE_VERSION), little-endian regardless of the host:
 *   0   8  magic "LTCMLPW1"
 *   8   4  u32 format version (2: the output activations above)
 *   12  4  u32 layer count (5)
 *   16 24  u32 width[0..5]
 *   40  4  u32 parameter count P
 *   44 4P  IEEE-754 binary32 parameters, layer by layer, W (row-major) then b
 *   44+4P 4 u32 CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of bytes [0, 44+4P)
 * Floats are encoded and decoded arithmetically from sign, exponent and mantissa bits, so the file reads
 * the same on big-endian hosts. */
size_t ltc_mlp_file_bytes(const ltc_mlp *mlp);
ltc_status ltc_mlp_write(const ltc_mlp *mlp, void *buf, size_t size, size_t *written, ltc_error *err);
/* Arena bytes ltc_mlp_read needs for a file of `size` bytes (an upper bound: 4 bytes per parameter slot plus
 * alignment). */
size_t ltc_mlp_read_bytes(size_t size);
/* Parse a weights file into arena memory. LTC_ERR_FORMAT (bad magic, truncated, inconsistent counts, widths
 * out of range), LTC_ERR_VERSION, LTC_ERR_CHECKSUM, LTC_ERR_NOT_FINITE (an Inf/NaN weight), LTC_ERR_NOMEM. */
ltc_status ltc_mlp_read(ltc_mlp *mlp, const void *buf, size_t size, ltc_arena *arena, ltc_error *err);

/* CRC-32 (zlib's) of a buffer, exposed for tools and tests. */
uint32_t ltc_crc32(const void *buf, size_t size);

#ifdef __cplusplus
}
#endif
#endif /* LTCIR_MLP_H */
