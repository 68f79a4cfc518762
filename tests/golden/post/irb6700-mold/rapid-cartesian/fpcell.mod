MODULE fpcell
  ! fpcell 0.1.0 fp-post: rapid program, cartesian targets
  ! cell irb6700-mold sha256:c7e320526dbb45810b3fb2326e337319d938ed7e7a392e279bcdc0ec758cba98
  ! trajectory sha256:8515e898220b1594c09d237d77e3157bff1841746b60d25f5c975b6422260d73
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
