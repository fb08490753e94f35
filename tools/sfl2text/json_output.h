// sfl2text --json: a whole scene as JSON.
#pragma once

#include <string>

#include "sfl/io.h"
#include "text_output.h"

namespace sfl2text {

/// JSON text of a string as stored: valid UTF-8 is kept, anything else is read as
/// Latin-1 (ISO 8859-1, each byte one code point) and written as UTF-8.
std::string to_utf8(const std::string& stored);

/// Writes the file of `reader` as JSON (docs/sfl2text.md), column by column and chunk by
/// chunk: floats as the shortest text that reads back as the same float, non-finite
/// ones as the strings "inf", "-inf" and "nan", strings through to_utf8().
void write_json(sfl::StreamReader& reader, TextOutput& out);

}  // namespace sfl2text
