/* tools/common/tool_pixel.c */
#include "tool_pixel.h"

#include <stdio.h>
#include <string.h>

#include "ltcir/image.h"

int tool_pixel_filter(const char *prog, const char *mode, unsigned box_ss, const ltc_dataset *ds, unsigned *supersample)
{
    ltc_alpha_census c;
    uint32_t f, frames = 0;
    memset(&c, 0, sizeof c);
    for (f = 0; ds && f < ds->frame_count; f++)
        if (ds->frames[f].image.data) {
            ltc_alpha_census_add(&c, &ds->frames[f].image);
            frames++;
        }
    return tool_pixel_filter_census(prog, mode, box_ss, &c, frames, supersample);
}

int tool_pixel_filter_census(const char *prog, const char *mode, unsigned box_ss, const ltc_alpha_census *census,
                             uint32_t frames, unsigned *supersample)
{
    ltc_alpha_census none;
    ltc_pixel_sampling s;
    if (!strcmp(mode, "point")) {
        *supersample = 1;
        printf("pixel_filter point (as given: the ray through each pixel centre)\n");
        return 0;
    }
    if (!strcmp(mode, "box")) {
        *supersample = box_ss;
        printf("pixel_filter box (as given: %u x %u rays over each pixel)\n", box_ss, box_ss);
        return 0;
    }
    if (strcmp(mode, "auto")) {
        fprintf(stderr, "%s: --pixel-filter %s: expected auto, point or box\n", prog, mode);
        return 2;
    }
    if (!census) {
        memset(&none, 0, sizeof none);
        census = &none;
    }
    s = ltc_alpha_census_sampling(census);
    *supersample = s == LTC_PIXEL_SAMPLING_POINT ? 1u : box_ss;
    if (s == LTC_PIXEL_SAMPLING_UNKNOWN)
        printf("pixel_filter box (%u x %u rays; the %u frames read show no silhouette in their alpha to tell)\n", box_ss,
               box_ss, frames);
    else
        printf("pixel_filter %s (read from the alpha of %u frames: %zu fractional pixels, %zu silhouette pixels)\n",
               s == LTC_PIXEL_SAMPLING_POINT ? "point" : "box", frames, census->fractional, census->silhouette);
    return 0;
}
