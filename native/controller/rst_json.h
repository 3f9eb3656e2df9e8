/* Reader of the RST design JSON that `orthoglide design --json` and `orthoglide build` write
 * (RstController.to_json): an object with the keys
 *     "R", "S", "T"  arrays of numbers (ascending powers of z⁻¹),
 *     "T_lead"       integer >= 0 [samples] (default 0),
 *     "Te"           sample period [s],
 *     "counts"       optional [len R, len S, len T], checked when present,
 * any other key ("controller", "design", ...) is skipped; a key's escapes mean what they mean to
 * Python's json ("\u0052" is R). A tiny strict JSON parser (plus Python's NaN / Infinity literals,
 * which the finiteness check then refuses). Used at initialisation only. */
#ifndef ORTHOGLIDE_RST_JSON_H
#define ORTHOGLIDE_RST_JSON_H

#include <stddef.h>

#include "rst.h"

/* Parse `text` (NUL-terminated) into *d (checked with rst_check). 0, or -1 with a message. */
int rst_parse_json(const char *text, rst_design *d, char *msg, size_t size);

/* Read the file at `path` (at most 4 MiB) and parse it. 0, or -1 with a message; the message of
 * a file that cannot be opened is exactly "not a file". */
int rst_read_json_file(const char *path, rst_design *d, char *msg, size_t size);

#endif
