#include <stdio.h>
#include <ltcir/ltcir.h>

static void sky(void *user, const float d[3], float rgb[3])  /* radiance in direction d (world, Z up) */
{ (void)user; rgb[0] = rgb[1] = 0.3f + 0.7f * (d[2] > 0 ? d[2] : 0); rgb[2] = 1.0f; }

int main(void)
{
    static unsigned char mem[1 << 20];
    const float n[3] = {0, 0, 1}, v[3] = {0.6f, 0, 0.8f};          /* normal, direction to the eye */
    const ltc_surface gold = {{1.0f, 0.77f, 0.34f}, 0.35f, 1.0f};   /* base colour, roughness, metallic */
    ltc_arena arena; ltc_error err = {0}; ltc_mapper mapper; ltc_light_mesh light; float rgb[3];
    ltc_arena_init(&arena, mem, sizeof mem);                         /* all memory: the caller's */
    if (ltc_mapper_init_mlp(&mapper, NULL, &err) != LTC_OK ||        /* the shipped LTC mapper */
        ltc_light_icosphere(&light, 2, LTC_GRADATION_AFFINE, sky, NULL, &arena, &err) != LTC_OK ||
        ltc_shade_point(&mapper, &light, ltc_simd_best(), n, v, &gold, &arena, rgb, NULL, &err) != LTC_OK)
        return fprintf(stderr, "%s: %s\n", ltc_status_str(err.status), err.message), 1;
    printf("ltcir %s: rgb %.4f %.4f %.4f, peak arena %zu bytes\n", ltc_version(), rgb[0], rgb[1], rgb[2],
           ltc_arena_high_water(&arena));
    return 0;
}
