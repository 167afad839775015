/* The Pixar-compatible point cloud C API (source compatible with code written
 * against PRMan's pointcloud.h, e.g. the tool of Kranzler 2011, ch. 4.1.1).
 *
 * Handles are opaque. Every function accepts NULL handles and returns a
 * failure code instead; nothing throws across this interface. Problems are
 * reported through shlight's error handler (util/error.h; stderr by default)
 * with the file name and byte offset.
 *
 * The arrays and strings returned for "vartypes"/"varnames" and by
 * PtcOpenPointCloudFile are owned by the library and stay valid for the life
 * of the process (code written for PRMan closes the input and then passes
 * them to PtcCreatePointCloudFile); they are shared between files with the
 * same variables and must not be modified or freed.
 */
#ifndef SHLIGHT_POINTCLOUD_H
#define SHLIGHT_POINTCLOUD_H

#ifdef __cplusplus
extern "C" {
#endif

typedef void *PtcPointCloud;

/* Writing. Creates a version 0, uncompressed file (atomically: the file appears
 * under filename only when PtcFinishPointCloudFile succeeds). NULL on failure. */
PtcPointCloud PtcCreatePointCloudFile(char *filename, int nvars, char **vartypes, char **varnames,
                                      float *world2eye, float *world2ndc, float *format);
/* 1 on success, 0 on failure (non-finite point/radius, I/O error). */
int PtcWriteDataPoint(PtcPointCloud pointcloud, float *point, float *normal, float radius,
                      float *data);
/* Fills in the header, renames the file into place and frees the handle. */
void PtcFinishPointCloudFile(PtcPointCloud pointcloud);

/* Reading. The older form fills *nvars and the caller's arrays vartypes[] and
 * varnames[] (which must have room for every variable) with pointers to
 * strings owned by the library. NULL on failure. */
PtcPointCloud PtcOpenPointCloudFile(char *filename, int *nvars, char **vartypes, char **varnames);
PtcPointCloud PtcSafeOpenPointCloudFile(char *filename);
/* Requests: "npoints" (int), "bbox" (6 floats), "datasize" (int), "world2eye"
 * (16 floats), "world2ndc" (16 floats), "format" (3 floats), "nvars" (int),
 * "vartypes" and "varnames" (a char** stored through result). 1 on success,
 * 0 for an unknown request, a NULL argument, or a count that does not fit. */
int PtcGetPointCloudInfo(PtcPointCloud pointcloud, char *request, void *result);
/* Reads the next point; 1 on success, 0 at the end or on damaged data. Any of
 * point, normal, radius, data may be NULL. */
int PtcReadDataPoint(PtcPointCloud pointcloud, float *point, float *normal, float *radius,
                     float *data);
void PtcClosePointCloudFile(PtcPointCloud pointcloud);

#ifdef __cplusplus
}

/* C++ callers often pass string literals ("npoints", a file name); ISO C++
 * does not convert those to char*, so these overloads accept const char* and
 * forward to the C functions above (which never modify the strings). */
inline PtcPointCloud PtcSafeOpenPointCloudFile(const char *filename) {
  return PtcSafeOpenPointCloudFile(const_cast<char *>(filename));
}
inline PtcPointCloud PtcOpenPointCloudFile(const char *filename, int *nvars, char **vartypes,
                                           char **varnames) {
  return PtcOpenPointCloudFile(const_cast<char *>(filename), nvars, vartypes, varnames);
}
inline PtcPointCloud PtcCreatePointCloudFile(const char *filename, int nvars, char **vartypes,
                                             char **varnames, float *world2eye, float *world2ndc,
                                             float *format) {
  return PtcCreatePointCloudFile(const_cast<char *>(filename), nvars, vartypes, varnames,
                                 world2eye, world2ndc, format);
}
inline int PtcGetPointCloudInfo(PtcPointCloud pointcloud, const char *request, void *result) {
  return PtcGetPointCloudInfo(pointcloud, const_cast<char *>(request), result);
}
#endif

#endif /* SHLIGHT_POINTCLOUD_H */
