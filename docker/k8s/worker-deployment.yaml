# Workers: scale with `kubectl scale deployment dptune-worker --replicas=16`. One worker per pod
# with --threads = its CPU request. DDS Security: each worker should have its own identity
# (worker-K); a Deployment gives all replicas the same pod template, so either accept one shared
# worker identity (--identity worker-1) or use a StatefulSet and pick worker-<ordinal + 1>.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: dptune-worker
  labels: {app: dptune, role: worker}
spec:
  replicas: 4
  selector:
    matchLabels: {app: dptune, role: worker}
  template:
    metadata:
      labels: {app: dptune, role: worker}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 10001}
      containers:
        - name: worker
          image: dptune:0.1.0
          args: ["worker", "--threads", "1"]
          env:
            - name: CYCLONEDDS_URI
              value: file:///etc/dptune/cyclonedds/unicast-peers.xml
            # Unicast discovery: the headless service of this namespace (downward API) resolves
            # to the coordinator's pod.
            - name: POD_NAMESPACE
              valueFrom: {fieldRef: {fieldPath: metadata.namespace}}
            - name: DDS_PEER1
              value: dptune-coordinator.$(POD_NAMESPACE).svc.cluster.local
          resources:
            requests: {cpu: "1", memory: 64Mi}
            limits: {memory: 256Mi}
