MODULE fpcell
  ! fpcell 0.1.0 fp-post: rapid program, cartesian targets
  ! cell kr210-liner sha256:0ba215d582f5e589b92fe36aef68cfee902aa0bcc0963e0c36490b81dd9704c7
  ! trajectory sha256:d852c80a551cd627aeda696cd955f98a02de5d08cbf487e5dbfe76158f19a01c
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
