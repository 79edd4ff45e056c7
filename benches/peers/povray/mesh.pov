// mesh.pov -- POV-Ray 3.7 peer of benches/mesh_scale.sh's scene: glass.pov's
// camera, lights, materials, table and wall, with the glass replaced by a
// mesh2 from obj2mesh2.py (MESH, declared in mesh.inc).
// (a hollow glass tumbler on a chequered table in front of a blue wall),
// written to the semantics of vitrum's rendering model (docs/model.md) as
// closely as POV-Ray's shading model allows.  See README.md beside this file for every
// known difference.
//
// Coordinates: vitrum is right-handed with z up; POV-Ray is left-handed with
// y up.  Every vitrum point (x, y, z) is written as POV <x, z, y> (macro P).
// Swapping two axes turns right- into left-handed, so the picture is not
// mirrored: vitrum's +x is screen-right, its +z is screen-up in both.
//
// Render (from this folder; linear output like vitrum's, which has no gamma):
//   povray +Iglass.pov +Oglass_pov.png +W400 +H400 -D +WT2 +FN File_Gamma=1.0
// Optional:  Declare=MTL=<n>   POV max_trace_level (default 9 = vitrum max_depth 8)
//            Declare=ADC=<x>   adc_bailout (default 0.001 = vitrum's default cutoff)

#version 3.7;

#macro P(X, Y, Z) <X, Z, Y> #end

// POV counts the primary ray as trace level 1: vitrum max_depth D (docs/model.md section 5.3)
// <-> max_trace_level D+1.
#ifndef (MTL) #declare MTL = 9; #end
#ifndef (ADC) #declare ADC = 0.001; #end   // Declare=ADC=<x> to change the bailout

global_settings {
  max_trace_level MTL
  adc_bailout ADC                        // vitrum [render] cutoff (0.001)
  assumed_gamma 1.0                      // linear working space, like vitrum
  ambient_light rgb <0.12, 0.12, 0.14>   // vitrum ambient (IA)
}

background { rgb <0.2, 0.2, 0.25> }      // vitrum background

// ---------------------------------------------------------------- camera
// vitrum's orbit camera (docs/model.md section 2.1): eye = look_at + radius*(cos el cos az, cos el sin az, sin el), up = +z,
// vertical fov.  POV's `angle` is the HORIZONTAL fov; with right = x*W/H and up = y
// the vertical half-extent is tan(angle/2)*H/W, so angle = 2 atan(tan(fov/2)*W/H)
// (= 38 degrees for a square image).
#declare LookAt = <0.0, 0.0, 1.2>;       // vitrum coordinates
#declare Radius = 6.5;
#declare Az     = radians(-90.0);
#declare El     = radians(18.0);
#declare VFov   = 38.0;
#declare Eye    = LookAt + Radius * <cos(El)*cos(Az), cos(El)*sin(Az), sin(El)>;
#declare Aspect = image_width / image_height;

camera {
  perspective
  location P(Eye.x, Eye.y, Eye.z)
  up    y
  right x * Aspect
  angle 2 * degrees(atan(tan(radians(VFov / 2)) * Aspect))
  look_at P(LookAt.x, LookAt.y, LookAt.z)
}

// ---------------------------------------------------------------- lights
// vitrum's point lights have no distance falloff; POV point lights have none unless
// fade_distance and fade_power are both > 0.
light_source { P( 4.0, -4.0, 7.0) color rgb <0.75, 0.75, 0.70> fade_power 0 }
light_source { P(-5.0, -2.0, 4.0) color rgb <0.35, 0.35, 0.45> fade_power 0 }

// ---------------------------------------------------------------- materials
// model: I = IA*KD*C + sum vis*(IL*KD*C*cos a + IL*KS*cos(b)^p) + (1-KD)*(r*IR + (1-r)*IT)
// POV:   ambient*ambient_light*C*opacity + diffuse*opacity*C*IL*cos a + phong*IL*cos(b)^phong_size
//        + reflectivity*IR + Old_Refract*fade*rgbTransm*(1-reflectivity)*IT   (conserve_energy)
// For opaque materials (no ior) the model has Fresnel r = 1: a constant mirror reflection of weight 1-KD.

// table: KD 0.75, KS 0.25, p 30, checker (0.85,0.78,0.62)/(0.35,0.22,0.12), 1-unit cells
// (uv repeat 10 over the 10x10 square).  The cell holding vitrum's (x,y) in [0,1)^2 gets the
// first colour (floor(u*10)+floor(v*10) even); POV's checker gives color 1 where
// floor(x)+floor(y)+floor(z) is even.  The pigment is shifted by -0.5 in POV y so that the
// table plane (POV y = 0) sits mid-cell in y and floor(y) = 0 everywhere on it.
#declare TableTex = texture {
  pigment { checker color rgb <0.85, 0.78, 0.62>, color rgb <0.35, 0.22, 0.12> translate <0, -0.5, 0> }
  finish  { ambient 0.75 diffuse 0.75 phong 0.25 phong_size 30 reflection 0.25 }
}

// wall: C (0.55,0.65,0.85), KD 0.9, KS 0
#declare WallTex = texture {
  pigment { color rgb <0.55, 0.65, 0.85> }
  finish  { ambient 0.9 diffuse 0.9 phong 0 reflection 0.1 }
}

// glass: C (0.92,0.96,1.0), KD 0.04, KS 0.9, p 150, ior 1.5, attenuation 4.0
//
// POV ties the eye ray's transmission and the shadow ray's transmission to the same
// pigment filter/transmit value.  A plain rgbt <C, 0.96> would give the right
// ambient/diffuse share (opacity 0.04) but would also dim every shadow ray by 0.96 at
// every surface it crosses (the model, docs/model.md section 6.4: shadows are dimmed by distance inside glass only).
// So the pigment is chosen with rgbTransm = S*C*F + T ~= 1 (shadow rays pass at full
// strength, to within +-0.08 %), and the (1-KD) factor on the refracted ray comes from
// the legacy finish `refraction` value (interior Old_Refract), which scales only the
// refracted / totally-internally-reflected eye ray, never shadows.
#declare GlassC  = <0.92, 0.96, 1.00>;
#declare GlassKD = 0.04;
#declare GlassS  = 2.0;                                    // pigment colour = S*C (> 1)
#declare GlassF  = 0.01;                                   // filter
#declare GlassT  = 1 - GlassF * GlassS * 0.96;             // transmit: rgbTransm = 1 at C = 0.96
#declare GlassOp = 1 - GlassF - GlassT;                    // POV 3.7 opacity = 1 - filter - transmit
#declare GlassK  = GlassKD / (GlassS * GlassOp);           // ambient = diffuse so that K*S*C*opacity = KD*C

#declare GlassTex = texture {
  pigment { color rgbft <GlassS*GlassC.x, GlassS*GlassC.y, GlassS*GlassC.z, GlassF, GlassT> }
  finish {
    ambient GlassK
    diffuse GlassK
    phong 0.9 phong_size 150
    reflection { 0.0, 1 - GlassKD fresnel on }   // (1-KD)*r, exact unpolarised Fresnel, TIR -> max
    conserve_energy                               // refracted ray scaled by 1 - reflectivity
    refraction 1 - GlassKD                        // (1-KD) on the refracted (and TIR) ray only
  }
}
#declare GlassInterior = interior {
  ior 1.5
  fade_distance 4.0    // vitrum attenuation D = 4
  fade_power 1001      // >= 1000: exp(-d/4); the model's is max(0, 1 - d/4) (same to first order)
}

// ---------------------------------------------------------------- geometry
triangle { P(-5.0, -5.0, 0.0), P( 5.0, -5.0, 0.0), P( 5.0, 5.0, 0.0) texture { TableTex } }
triangle { P(-5.0, -5.0, 0.0), P( 5.0,  5.0, 0.0), P(-5.0, 5.0, 0.0) texture { TableTex } }
triangle { P(-5.0, 5.0, 0.0), P( 5.0, 5.0, 0.0), P( 5.0, 5.0, 6.0) texture { WallTex } }
triangle { P(-5.0, 5.0, 0.0), P( 5.0, 5.0, 6.0), P(-5.0, 5.0, 6.0) texture { WallTex } }

#include "mesh.inc"
object { MESH translate <0, 0.001, 0> texture { GlassTex } interior { GlassInterior } }
