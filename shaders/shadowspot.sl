/* shadowspot: the spotlight with a shadow map (the classic companion of the
 * RISpec spotlight). shadowname is a depth map (util/texture.h WriteDepthMap
 * or a renderer's shadow pass); its shadow() result (0 lit, 1 occluded)
 * attenuates the light. blur and samples soften the edge, bias avoids
 * self-shadowing. */
light shadowspot(float intensity = 1;
                 color lightcolor = 1;
                 point from = point "shader" (0, 0, 0);
                 point to = point "shader" (0, 0, 1);
                 float coneangle = radians(30);
                 float conedeltaangle = radians(5);
                 float beamdistribution = 2;
                 string shadowname = "";
                 float blur = 0;
                 float samples = 16;
                 float bias = 0.01;)
{
    uniform vector axis = normalize(to - from);
    uniform float cosoutside = cos(coneangle);
    uniform float cosinside = cos(coneangle - conedeltaangle);
    illuminate(from, axis, coneangle) {
        float cosangle = (L . axis) / length(L);
        float atten = pow(cosangle, beamdistribution) / (L . L);
        atten *= smoothstep(cosoutside, cosinside, cosangle);
        if (shadowname != "")
            atten *= 1 - shadow(shadowname, Ps, "blur", blur, "samples", samples, "bias", bias);
        Cl = atten * intensity * lightcolor;
    }
}
