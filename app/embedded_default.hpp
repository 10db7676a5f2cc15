#pragma once
namespace rig_app {
extern const char* const kEmbeddedDefaultName;
extern const char* const kEmbeddedDefault;
}
