/* repr.h -- Python's repr() of a float, for messages that read like the Python flavour's. */
#ifndef ORTHOGLIDE_REPR_H
#define ORTHOGLIDE_REPR_H

/* "0.31058", "1e-09", "100.0", "inf", "nan" as Python prints them; `buffer` needs 32 bytes.
 * Also declared in model.h (the contract), identically. */
const char *model_repr(double value, char *buffer);

#endif
