#pragma once
// glibc heap settings for programs that process camera frames (the daemon, the recognition and
// panorama tools, the benchmarks).

namespace robotd {

// Image pyramids (tens of MB per 640x480 frame) would otherwise be mmapped and returned to the
// kernel at every frame, then faulted in again: measured up to 5x the DoG extraction time
// (docs/sift_recognition.md, "Measured"). Keeps blocks below 64 MB in the heap and trims it only
// above 256 MB. Call it first thing in main().
void KeepImageBuffersInHeap();

}  // namespace robotd
