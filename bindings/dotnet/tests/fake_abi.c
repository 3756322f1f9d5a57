/* A library that claims Solstice ABI 2.0, for the test that Solstice.Net refuses another major. */
#include <stdint.h>

uint32_t sol_abi_version(void) { return 2u << 16; }
