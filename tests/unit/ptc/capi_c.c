/* Plain C use of pointcloud.h: the header must compile as C. */
#include <pointcloud.h>

#include <stdlib.h>

int ShlPtcCApiFromC(const char *path, int *npoints, float *firstRadius) {
  PtcPointCloud c = PtcSafeOpenPointCloudFile((char *)path);
  int datasize = 0, count = 0;
  float p[3], n[3], r;
  float *data;
  if (!c) return -1;
  if (!PtcGetPointCloudInfo(c, (char *)"npoints", npoints)) return -2;
  PtcGetPointCloudInfo(c, (char *)"datasize", &datasize);
  data = (float *)malloc(sizeof(float) * (size_t)(datasize > 0 ? datasize : 1));
  while (PtcReadDataPoint(c, p, n, &r, data)) {
    if (count == 0) *firstRadius = r;
    ++count;
  }
  free(data);
  PtcClosePointCloudFile(c);
  return count;
}
