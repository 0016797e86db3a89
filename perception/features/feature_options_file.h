#pragma once
// FeatureOptions in robotd's binary model files (the object database, format 2 onwards; the
// vocabulary tree, format 3 onwards), so that frames are described as the models were (issue 15:
// a frame described otherwise than its models loses recall silently).

#include <string>

#include "core/binary_format.h"
#include "perception/features/feature_options.h"

namespace robotd::perception {

// Every stored field, then dog.first_octave_scale.
void WriteFeatureOptions(BinaryWriter& writer, const FeatureOptions& options);

// What model files that did not record first_octave_scale (or no options at all) were extracted
// with: the defaults of then, the doubled octave (2).
FeatureOptions FeatureOptionsBeforeFirstOctaveWasStored();

// Reads what WriteFeatureOptions wrote. Files written before first_octave_scale was stored
// (`with_first_octave_scale` false) get the doubled octave, as above. Out-of-range values fail the
// reader (FileError naming the file).
FeatureOptions ReadFeatureOptions(BinaryReader& reader, bool with_first_octave_scale);

// "" when every stored field is equal; otherwise the first that differs, e.g.
// "dog.first_octave_scale: 1 against 2".
std::string FeatureOptionsDifference(const FeatureOptions& a, const FeatureOptions& b);

}  // namespace robotd::perception
