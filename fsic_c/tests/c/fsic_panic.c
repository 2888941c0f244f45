/* The firmware's side of the library's panic contract (see fsic.h): a real drive switches its
 * power stage off here; a test program stops at once. */
#include <stdlib.h>

#include "fsic.h"

void fsic_panic(void) {
    abort();
}
