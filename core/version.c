/* core/version.c */
#include "ltcir/ltcir.h"

#define LTC__STR2(x) #x
#define LTC__STR(x) LTC__STR2(x)

const char *ltc_version(void)
{
    return LTC__STR(LTC_VERSION_MAJOR) "." LTC__STR(LTC_VERSION_MINOR) "." LTC__STR(LTC_VERSION_PATCH);
}

int ltc_version_number(void) { return LTC_VERSION_NUMBER; }
