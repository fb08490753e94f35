// sfl2text --json: a whole scene as JSON.
#pragma once

#include <string>

#include "sfl/scene.h"
#include "text_output.h"

namespace sfl2text {

/// JSON text of a string as stored: valid UTF-8 is kept, anything else is read as
/// Latin-1 (ISO 8859-1, each byte one code point) and written as UTF-8.
std::string to_utf8(const std::string& stored);

/// Writes `scene` as JSON (docs/sfl2text.md): non-finite floats as the strings
/// "inf", "-inf" and "nan", strings through to_utf8().
void write_json(const sfl::Scene& scene, TextOutput& out);

}  // namespace sfl2text
