// A plugin in the shape of the thesis' appendix C.4 (PRMan-era source):
// C headers, everything inside one extern "C" block, RSLEXPORT entry
// functions, RtMatrix from rx.h, the Ptc API from pointcloud.h, a table
// terminated by a bare NULL and RslPublicFunctions defined in the block.
// It must compile against our headers unchanged and behave the same.
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "RslPlugin.h"
#include "pointcloud.h"
#include "rx.h"

extern "C" {

// float radial(float x, float y) = sqrt(x*x + y*y), the C.4 loop idiom
RSLEXPORT int radial(RslContext* rslContext, int argc, const RslArg* argv[]) {
  RslFloatIter result(argv[0]);
  RslFloatIter x(argv[1]);
  RslFloatIter y(argv[2]);
  int gridsize = argv[0]->NumValues();
  for (int g = 0; g < gridsize; ++g) {
    *result = sqrtf((*x) * (*x) + (*y) * (*y));
    ++x;
    ++y;
    ++result;
  }
  return 0;
}

// uniform matrix cloudCamera(uniform string): world2eye of a point cloud
RSLEXPORT int cloudCamera(RslContext* rslContext, int argc, const RslArg* argv[]) {
  RtMatrix camera;
  RslMatrixIter result(argv[0]);
  RslStringIter fname(argv[1]);
  PtcPointCloud cloud = PtcSafeOpenPointCloudFile(*fname);
  if (cloud != NULL) {
    PtcGetPointCloudInfo(cloud, (char*)"world2eye", &camera);
    int gridsize = argv[0]->NumValues();
    for (int g = 0; g < gridsize; g++) {
      for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) (*result)[i][j] = camera[i][j];
      ++result;
    }
    PtcClosePointCloudFile(cloud);
  }
  return 0;
}

static RslFunction myFunctions[] = {
    {"float radial(float,float)", radial, NULL, NULL},
    {"uniform matrix cloudCamera(uniform string)", cloudCamera, NULL, NULL, NULL, NULL},
    NULL};
RSLEXPORT RslFunctionTable RslPublicFunctions(myFunctions);
};
