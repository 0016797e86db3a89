// ThreadSanitizer suppressions for the drivers test program. Only uninstrumented third-party
// libraries are listed, whose own synchronisation TSan cannot see:
// - FFmpeg decodes videos with its own frame threads (OpenCV's VideoCapture in the file camera);
//   the reports are between FFmpeg's worker threads and its buffer pool (av_buffer_unref).
// - GDAL, which OpenCV's imgcodecs initialises on the first image read or write, takes two of its
//   own mutexes in both orders inside one thread while registering drivers.
// Our own code is instrumented and is not suppressed.
extern "C" const char* __tsan_default_suppressions() {
  return "race:libavcodec.so\n"
         "race:libavutil.so\n"
         "race:libavformat.so\n"
         "deadlock:libgdal.so\n";
}
