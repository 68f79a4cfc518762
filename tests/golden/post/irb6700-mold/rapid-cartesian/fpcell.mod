MODULE fpcell
  ! fpcell 0.1.0 fp-post: rapid program, cartesian targets
  ! cell irb6700-mold sha256:be23ebadd8f1b0cbf0eff1a9d4863dbb05735e8d24a43ec1331b55ec29158f6d
  ! trajectory sha256:0ba0b58261938e7b396a96cada46cd34d9bc8c2297297d1c1f459738da52f1ab
  ! config sha256:c97ffa3cb85654a3552fa575eb223fcc450b121264c0ed5747d665a81fbedcec
  ! courses (2): synthetic/000 synthetic/001
  PERS tooldata tHead:=[TRUE,[[0.000,0.000,400.000],[1.0000000,0.0000000,0.0000000,0.0000000]],[50.000,[0.000,0.000,200.000],[1,0,0,0],0,0,0]];
  TASK PERS wobjdata wPart:=[FALSE,FALSE,"STN1",[[0,0,0],[1,0,0,0]],[[0.000,0.000,81.000],[1.0000000,0.0000000,0.0000000,0.0000000]]];
  PROC main()
    ConfJ\On;
    ConfL\On;
    ActUnit STN1;
    fpcell_01_run;
    DeactUnit STN1;
  ENDPROC
ENDMODULE
