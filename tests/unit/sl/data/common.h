// Shared settings for the test shaders.
#ifndef SAMPLES
#define SAMPLES 16
#endif
