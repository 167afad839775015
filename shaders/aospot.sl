/* aospot: a spot light darkened by ambient occlusion, the AO baseline of
 * thesis tables 6.4 / 6.5 as shpass' AO and PointAO passes use it. Its cone
 * and intensity are shLight's (no falloff with distance or angle), so the
 * images differ only in how the shadow is made: 1 - occlusion() at the
 * shaded point instead of the relit SH visibility.
 *   coneangle    half-angle of the cone around shader-space +z (radians)
 *   samples      occlusion rays (or the point-based lookup's samples)
 *   pointbased   1: point-based occlusion from the _area cloud `filename`
 */
light aospot(float intensity = 1;
             color lightcolor = 1;
             float coneangle = radians(30);
             float samples = 256;
             float maxdist = 1e30;
             float bias = 0.01;
             float pointbased = 0;
             string filename = "";
             output varying float __occlusion = 0;)
{
    point from = point "shader" (0, 0, 0);
    vector axis = normalize(vector "shader" (0, 0, 1));
    normal Ns = normalize(N);
    illuminate(from, axis, coneangle) {
        float occ = 0;
        if (pointbased != 0)
            occ = occlusion(Ps, Ns, samples, "pointbased", 1, "filename", filename, "maxdist", maxdist);
        else
            occ = occlusion(Ps, Ns, samples, "maxdist", maxdist, "bias", bias);
        __occlusion = occ;
        Cl = intensity * lightcolor * (1 - occ);
    }
}
