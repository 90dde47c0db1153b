#pragma once

#include <string>

namespace ramone::wire {

// Where the shipped loopback config is looked for, in this order:
//   1. <dir of the executable>/../../deploy/cyclonedds/loopback.xml (build/bin in the source tree)
//   2. <dir of the executable>/../share/ramone-tune/cyclonedds/loopback.xml (an installed tree)
//   3. <source tree the binary was built from>/deploy/cyclonedds/loopback.xml
// Returns the first that exists, or "" when none does.
std::string FindLoopbackConfig();

// Makes the loopback config the default: when CYCLONEDDS_URI is unset or empty,
// sets it to file://<FindLoopbackConfig()>. Must run before the first DDS call
// of the process (Cyclone reads the variable when the domain is created).
// Returns the URI in effect. Throws std::runtime_error when CYCLONEDDS_URI is
// unset and no loopback config is found, rather than falling back to Cyclone's
// built-in default, which uses every network interface; likewise when CYCLONEDDS_URI is set
// but none of its sources has a <General> section (e.g. secure.xml without a network config).
std::string UseLoopbackConfigByDefault();

}  // namespace ramone::wire
