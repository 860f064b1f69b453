/* The reference mikktspace.c from the directory given to
 * ./configure --with-mikktspace=DIR, for tbn-bench alone. It is included here
 * rather than listed as a source because automake builds sources of this tree
 * only; this file is the whole of the build's part in it. */
#include "mikktspace.c"
