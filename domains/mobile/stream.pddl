; Streams of the Fetch mobile domain, implemented in migu-tamp's `manipulation` module (the
; grasp, placement and collision streams are the tabletop domain's).
(define (stream fetch-mobile)
  (:stream sample-grasp
    :inputs (?o)
    :domain (Graspable ?o)
    :outputs (?g)
    :certified (Grasp ?o ?g))
  (:stream sample-place
    :inputs (?o ?s)
    :domain (Stackable ?o ?s)
    :outputs (?p)
    :certified (and (Pose ?o ?p) (Supported ?o ?p ?s)))
  (:stream sample-stack
    :inputs (?o ?o2 ?p2)
    :domain (and (Support ?o ?o2) (Pose ?o2 ?p2))
    :outputs (?p)
    :certified (and (Pose ?o ?p) (SupportedBy ?o ?p ?o2 ?p2)))
  (:stream sample-near
    :inputs (?o ?r)
    :domain (and (Graspable ?o) (Point ?r))
    :outputs (?p)
    :certified (and (Pose ?o ?p) (NearPose ?o ?p ?r)))
  ; Base poses from the inverse-reachability map, solved and ranked; the arm trajectory
  ; from the carry configuration to the grasp at the chosen base, among the objects where
  ; they stand.
  (:stream base-pose-for-grasp
    :inputs (?o ?p ?g)
    :domain (and (Pose ?o ?p) (Grasp ?o ?g))
    :fluents (AtPose)
    :outputs (?q ?t)
    :certified (and (BConf ?q) (Traj ?t) (Kin ?o ?p ?g ?q ?t)))
  (:stream plan-base-motion
    :inputs (?q1 ?q2)
    :domain (and (BConf ?q1) (BConf ?q2))
    :fluents (AtPose)
    :outputs (?t)
    :certified (and (Traj ?t) (BaseMotion ?q1 ?t ?q2)))
  (:stream plan-base-holding-motion
    :inputs (?q1 ?q2 ?o ?g)
    :domain (and (BConf ?q1) (BConf ?q2) (Grasp ?o ?g))
    :fluents (AtPose)
    :outputs (?t)
    :certified (and (Traj ?t) (BaseHoldingMotion ?q1 ?t ?q2 ?o ?g)))
  (:stream test-cfree-pose-pose
    :inputs (?o ?p ?o2 ?p2)
    :domain (and (Pose ?o ?p) (Pose ?o2 ?p2))
    :certified (CFreePosePose ?o ?p ?o2 ?p2))
  (:stream test-cfree-traj-pose
    :inputs (?t ?o2 ?p2)
    :domain (and (Traj ?t) (Pose ?o2 ?p2))
    :certified (CFreeTrajPose ?t ?o2 ?p2))
)
