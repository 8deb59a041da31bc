// Process-wide allocator settings for the programs that score many predicted contours.
#pragma once

namespace unfurl {

// Keeps freed heap memory in the process instead of handing it back to the kernel at once.
// Each predicted contour (vision::predict_contour) allocates and frees a few hundred KB (its mask
// and OpenCV's bordered copy in cv::findContours); with glibc's defaults every free shrank the
// heap and the next call faulted the pages back in, with a TLB shootdown across the cores: 38% of
// a predicted contour's time in `build/bench/vision_bench` (277 µs → 172 µs with this). Sets
// M_TRIM_THRESHOLD to 256 MB and M_MMAP_THRESHOLD to 32 MB (glibc's largest). Call once at the
// start of main(), before threads start; harmless to call again.
void keep_freed_heap_memory();

}  // namespace unfurl
