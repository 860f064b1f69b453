/* Status strings and the version (the header's, which the tests hold to the
 * package's). */
#include "internal.h"

const char *tbn_status_string(tbn_status status)
{
    switch (status) {
    case TBN_OK:           return "success";
    case TBN_E_NULL:       return "a required pointer is NULL";
    case TBN_E_RANGE:      return "a count, index, size, stride or enum value is out of range";
    case TBN_E_DEGENERATE: return "the input has no unique answer";
    case TBN_E_SCRATCH:    return "scratch memory is missing or too small";
    case TBN_E_FORMAT:     return "unsupported pixel format or encoding";
    }
    return "unknown tbn_status";
}

const char *tbn_version_string(void)
{
    return TBN_VERSION_STRING;
}
