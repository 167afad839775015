/* areabake: bakes each shading point's micropolygon area into the "_area"
 * channel of a point cloud, the disks point-based occlusion rasterises
 * (shpass' PointAO pass, then occlusion(..., "pointbased", 1)).
 *   filename   the point cloud to write ("" bakes nothing)
 */
surface areabake(string filename = "";)
{
    normal Nn = normalize(N);
    float a = area(P);
    if (filename != "")
        bake3d(filename, "_area", P, Nn, "_area", a, "interpolate", 1);
    Ci = Cs;
    Oi = Os;
}
