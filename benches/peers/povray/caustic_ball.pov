// caustic_ball.pov -- POV-Ray 3.7 peer of ../../scenes/caustic_ball.toml:
// a clear glass ball (ior 1.5, Fresnel reflection) over a matte floor under
// one lamp that does not fall off, seen from above, with POV-Ray's photon
// map for the caustic. vitrum coordinates (x, y, z) are written as POV
// <x, z, y> (macro P), as glass.pov does.
//
//   povray +Icaustic_ball.pov +O/tmp/ball.png +W400 +H400 -D +WT2 +FN File_Gamma=1.0 Declare=COUNT=1000000
//
// Declare=COUNT=<n>: photons shot (global photons { count n }); COUNT=0
// renders without photons (the floor's direct light only, as vitrum's
// `solid` shadows).

#version 3.7;
#macro P(X, Y, Z) <X, Z, Y> #end
#ifndef (COUNT) #declare COUNT = 1000000; #end

global_settings {
  max_trace_level 9
  adc_bailout 0.001
  assumed_gamma 1.0
  ambient_light rgb 0
  #if (COUNT > 0)
  photons { count COUNT  autostop 0  jitter 0.4 }
  #end
}
background { rgb 0 }

// vitrum's orbit camera at radius 4, azimuth -90, elevation 89, fov 40.
#declare LookAt = <0, 0, 0>;
#declare Az = radians(-90.0);
#declare El = radians(89.0);
#declare Eye = LookAt + 4.0 * <cos(El)*cos(Az), cos(El)*sin(Az), sin(El)>;
camera {
  perspective
  location P(Eye.x, Eye.y, Eye.z)
  up y
  right x * image_width / image_height
  angle 2 * degrees(atan(tan(radians(20.0)) * image_width / image_height))
  sky P(0, 0, 1)
  look_at P(LookAt.x, LookAt.y, LookAt.z)
}

light_source {
  P(0.6, -0.4, 6.0) color rgb 1 fade_power 0
  photons { refraction on reflection on }
}

// floor: kd 1, colour 0.8
plane { y, 0
  texture { pigment { rgb 0.8 } finish { ambient 0 diffuse 1 specular 0 } }
}

// the ball: clear glass, Fresnel reflection and refraction
sphere { P(0, 0, 1), 0.6
  material {
    texture {
      pigment { rgbf <1, 1, 1, 1> }
      finish { ambient 0 diffuse 0 specular 0 reflection { 0, 1 fresnel on } conserve_energy }
    }
    interior { ior 1.5 }
  }
  photons { target refraction on reflection on collect off }
}
