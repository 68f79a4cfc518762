MODULE fpcell
  ! fpcell 0.1.0 fp-post: rapid program, cartesian targets
  ! cell kr210-liner sha256:01766f05be3b67c3599fa2ed3bafdaf4f42df96389beac97fca061a13010adef
  ! trajectory sha256:f83a9381a9c5762d132075e2577aafafce085688931886a0aa917e59f63ab9ed
  ! config sha256:3578534ae844214361f5750872d24ae872782681f313a9bfb85d0d3ca01ebcbd
  ! courses (2): synthetic/000 synthetic/001
  PERS tooldata tHead:=[TRUE,[[0.000,0.000,400.000],[1.0000000,0.0000000,0.0000000,0.0000000]],[50.000,[0.000,0.000,200.000],[1,0,0,0],0,0,0]];
  TASK PERS wobjdata wPart:=[FALSE,FALSE,"STN1",[[0,0,0],[1,0,0,0]],[[1200.000,0.000,0.000],[1.0000000,0.0000000,0.0000000,0.0000000]]];
  PROC main()
    ConfJ\On;
    ConfL\On;
    ActUnit STN1;
    fpcell_01_run;
    DeactUnit STN1;
  ENDPROC
ENDMODULE
